#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <thread>

#include "amr/control/timing_stats.hpp"
#include "amr/core/clock.hpp"
#include "amr/core/seqlock.hpp"
#include "amr/hal/realtime.hpp"

namespace amr::control {

/// A fixed-rate thread with absolute deadlines (clock_nanosleep(CLOCK_MONOTONIC,
/// TIMER_ABSTIME)): the deadline advances by exactly one period per cycle, so there is no
/// drift. A cycle that starts after its successor's deadline is an overrun: it is counted and
/// the missed deadlines are skipped (never a burst of catch-up cycles).
///
/// Where permitted the thread runs SCHED_FIFO at the configured priority with mlockall and an
/// optional CPU pin; where not, it says so once (realtime_refused()) and runs normally.
///
/// The body is called once per cycle with the cycle's start time. The loop itself allocates
/// nothing and takes no lock after start(); statistics are published every `publish_every`
/// cycles through a SeqLock, readable from any thread.
class PeriodicLoop {
 public:
  struct Options {
    std::string name = "control";
    double rate_hz = 100.0;
    hal::RealtimeRequest realtime{};
    int publish_every = 100;  ///< cycles between statistics updates
  };
  using Body = std::function<void(core::Nanoseconds cycle_start)>;

  PeriodicLoop(Options options, Body body);
  ~PeriodicLoop();
  PeriodicLoop(const PeriodicLoop&) = delete;
  PeriodicLoop& operator=(const PeriodicLoop&) = delete;

  /// Starts the thread; returns once it applied (or was refused) its real-time settings.
  void start();
  /// Asks the thread to finish its current cycle and joins it.
  void stop();

  LoopTimingStats stats() const noexcept { return stats_.read(); }
  /// What the system refused at start ("" when all was granted). Valid after start().
  const std::string& realtime_refused() const noexcept { return realtime_.refused; }
  const hal::RealtimeResult& realtime() const noexcept { return realtime_; }

 private:
  void run();

  Options options_;
  Body body_;
  core::SteadyClock clock_;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<bool> started_{false};
  hal::RealtimeResult realtime_{};
  core::SeqLock<LoopTimingStats> stats_{};
};

}  // namespace amr::control
