// Replacement global allocation functions that count per thread (see alloc_counter.hpp).
#include "amr/test_support/alloc_counter.hpp"

#include <cstdlib>
#include <new>

namespace amr::test_support {
namespace {
thread_local std::uint64_t t_allocations = 0;
}  // namespace

namespace detail {
void note_allocation() noexcept {
  ++t_allocations;
}
}  // namespace detail

std::uint64_t allocations_on_this_thread() noexcept {
  return t_allocations;
}

AllocationCounter::AllocationCounter() noexcept : start_(t_allocations) {}

std::uint64_t AllocationCounter::count() const noexcept {
  return t_allocations - start_;
}

}  // namespace amr::test_support

namespace {
void* counted_alloc(std::size_t size) noexcept {
  amr::test_support::detail::note_allocation();
  return std::malloc(size == 0 ? 1 : size);
}
void* counted_alloc_or_throw(std::size_t size) {
  if (void* p = counted_alloc(size)) {
    return p;
  }
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) {
  return counted_alloc_or_throw(size);
}
void* operator new[](std::size_t size) {
  return counted_alloc_or_throw(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return counted_alloc(size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return counted_alloc(size);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}
