#pragma once

#include <atomic>
#include <cstdint>

#include "amr/core/clock.hpp"

namespace amr::costmap {

/// "New input arrived": any number of writers bump it, the compose thread sleeps on it.
///
/// notify() is wait-free for the writer (an atomic increment plus a FUTEX_WAKE system call,
/// which never sleeps), so a DDS listener thread is never blocked by the compose thread.
/// wait() sleeps on the counter with FUTEX_WAIT, so a notify() between reading the counter and
/// sleeping is never lost.
class InputSignal {
 public:
  void notify() noexcept;
  /// Events so far (acquire: the inputs published before notify() are visible after it).
  std::uint32_t count() const noexcept { return counter_.load(std::memory_order_acquire); }
  /// Blocks until count() != `seen` or `timeout` passed (relative, monotonic). Not real-time.
  void wait(std::uint32_t seen, core::Nanoseconds timeout) const noexcept;

 private:
  mutable std::atomic<std::uint32_t> counter_{0};
};

}  // namespace amr::costmap
