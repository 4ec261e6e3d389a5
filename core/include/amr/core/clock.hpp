#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>

namespace amr::core {

/// Time since a clock's epoch. Steady time and simulated time share this type so every
/// component can run in real time or in lockstep without change.
using Nanoseconds = std::chrono::nanoseconds;

constexpr double to_seconds(Nanoseconds t) noexcept {
  return static_cast<double>(t.count()) * 1e-9;
}
constexpr Nanoseconds from_seconds(double s) noexcept {
  return Nanoseconds(static_cast<std::int64_t>(s * 1e9));
}

/// A source of time. now() is safe to call from any thread, real-time threads included
/// (no allocation, no lock).
class Clock {
 public:
  virtual ~Clock() = default;
  virtual Nanoseconds now() const noexcept = 0;
  /// Blocks until now() >= t (returns at once when it already is).
  virtual void sleep_until(Nanoseconds t) = 0;
};

/// CLOCK_MONOTONIC: never jumps, counts from boot.
class SteadyClock final : public Clock {
 public:
  Nanoseconds now() const noexcept override;
  /// clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME): absolute deadline, immune to drift.
  void sleep_until(Nanoseconds t) override;
};

/// Simulated time, advanced explicitly by a lockstep scheduler. now() is an atomic load;
/// sleep_until() waits on a condition variable, so only non-real-time code may call it.
class SimClock final : public Clock {
 public:
  explicit SimClock(Nanoseconds start = Nanoseconds{0}) : now_ns_(start.count()) {}
  Nanoseconds now() const noexcept override {
    return Nanoseconds(now_ns_.load(std::memory_order_acquire));
  }
  void sleep_until(Nanoseconds t) override;
  /// Moves time forward by dt (>= 0) and wakes sleepers whose deadline passed.
  void advance(Nanoseconds dt);
  /// Sets the time; it never goes backwards (an earlier t is ignored).
  void set(Nanoseconds t);

 private:
  std::atomic<std::int64_t> now_ns_;
  std::mutex mutex_;
  std::condition_variable advanced_;
};

}  // namespace amr::core
