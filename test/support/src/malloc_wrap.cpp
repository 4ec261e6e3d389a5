// Link-time wrappers for malloc & co. (-Wl,--wrap=malloc ...): count into the same per-thread
// counter as operator new. Only targets linked with --wrap reference these symbols, so only
// they pull this object out of the static library.
#include <cstddef>

#include "amr/test_support/alloc_counter.hpp"

extern "C" {
void* __real_malloc(std::size_t size);                 // NOLINT(readability-identifier-naming)
void* __real_calloc(std::size_t n, std::size_t size);  // NOLINT(readability-identifier-naming)
void* __real_realloc(void* p, std::size_t size);       // NOLINT(readability-identifier-naming)

void* __wrap_malloc(std::size_t size) {  // NOLINT(readability-identifier-naming)
  amr::test_support::detail::note_allocation();
  return __real_malloc(size);
}
void* __wrap_calloc(std::size_t n, std::size_t size) {  // NOLINT(readability-identifier-naming)
  amr::test_support::detail::note_allocation();
  return __real_calloc(n, size);
}
void* __wrap_realloc(void* p, std::size_t size) {  // NOLINT(readability-identifier-naming)
  amr::test_support::detail::note_allocation();
  return __real_realloc(p, size);
}
}
