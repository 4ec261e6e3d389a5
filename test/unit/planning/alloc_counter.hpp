#pragma once

#include <cstddef>

namespace amr::planning::test {

/// Number of operator new calls on this thread so far (the replacement operators live in
/// alloc_counter.cpp, linked into the tests that prove "no allocation").
std::size_t allocations_on_this_thread() noexcept;

}  // namespace amr::planning::test
