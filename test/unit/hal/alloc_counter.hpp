#pragma once

#include <cstdint>

namespace amr::test_support {

/// Counts global operator new calls made by the current thread while a scope is active, to
/// prove real-time paths allocate nothing.
class AllocationCounter {
 public:
  AllocationCounter();
  ~AllocationCounter();
  AllocationCounter(const AllocationCounter&) = delete;
  AllocationCounter& operator=(const AllocationCounter&) = delete;
  std::uint64_t count() const noexcept;
};

}  // namespace amr::test_support
