#include "amr/costmap/input_signal.hpp"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <climits>
#include <ctime>

namespace amr::costmap {

static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t),
              "futex needs a plain 32-bit word");

void InputSignal::notify() noexcept {
  counter_.fetch_add(1, std::memory_order_acq_rel);
  // FUTEX_WAKE never blocks; no sleeper -> the call is a cheap no-op.
  syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&counter_), FUTEX_WAKE_PRIVATE, INT_MAX,
          nullptr, nullptr, 0);
}

void InputSignal::wait(std::uint32_t seen, core::Nanoseconds timeout) const noexcept {
  if (counter_.load(std::memory_order_acquire) != seen || timeout.count() <= 0) {
    return;
  }
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(timeout.count() / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(timeout.count() % 1'000'000'000);
  // Returns at once (EAGAIN) when the counter already moved on: no lost wake-up.
  syscall(SYS_futex, reinterpret_cast<std::uint32_t*>(&counter_), FUTEX_WAIT_PRIVATE, seen, &ts,
          nullptr, 0);
}

}  // namespace amr::costmap
