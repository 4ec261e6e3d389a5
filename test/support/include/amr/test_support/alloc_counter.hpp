#pragma once

#include <cstdint>

namespace amr::test_support {

/// Proves "no allocation" on real-time paths. Linking amr_test_alloc_counter replaces the
/// global operator new / new[] (all forms) with counting versions; every call is counted per
/// thread. A test target that also links with `-Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc`
/// counts direct malloc & co. calls from every static library as well (the wrappers live in
/// the same library and are only pulled in by --wrap). An operator new then counts twice
/// (itself and its malloc): harmless, the tests expect zero.
class AllocationCounter {
 public:
  /// Starts counting the current thread's allocations from zero.
  AllocationCounter() noexcept;
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  ~AllocationCounter() = default;
  /// Allocations made by this thread since construction.
  std::uint64_t count() const noexcept;

 private:
  std::uint64_t start_;
};

/// Allocations made by the current thread since it started (for before/after comparisons).
std::uint64_t allocations_on_this_thread() noexcept;

namespace detail {
/// Called by every counting allocation function.
void note_allocation() noexcept;
}  // namespace detail

}  // namespace amr::test_support
