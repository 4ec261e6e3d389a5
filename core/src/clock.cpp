#include "amr/core/clock.hpp"

#include <cerrno>
#include <ctime>

namespace amr::core {

Nanoseconds SteadyClock::now() const noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return Nanoseconds(static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec);
}

void SteadyClock::sleep_until(Nanoseconds t) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t.count() / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t.count() % 1'000'000'000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

void SimClock::sleep_until(Nanoseconds t) {
  std::unique_lock lock(mutex_);
  advanced_.wait(lock, [&] { return now() >= t; });
}

void SimClock::advance(Nanoseconds dt) {
  if (dt.count() <= 0) {
    return;
  }
  {
    std::lock_guard lock(mutex_);
    now_ns_.fetch_add(dt.count(), std::memory_order_acq_rel);
  }
  advanced_.notify_all();
}

void SimClock::set(Nanoseconds t) {
  {
    std::lock_guard lock(mutex_);
    std::int64_t current = now_ns_.load(std::memory_order_acquire);
    if (t.count() <= current) {
      return;
    }
    now_ns_.store(t.count(), std::memory_order_release);
  }
  advanced_.notify_all();
}

}  // namespace amr::core
