#include "amr/control/periodic_loop.hpp"

#include <cmath>

namespace amr::control {

PeriodicLoop::PeriodicLoop(Options options, Body body)
    : options_(std::move(options)), body_(std::move(body)) {}

PeriodicLoop::~PeriodicLoop() {
  stop();
}

void PeriodicLoop::start() {
  if (thread_.joinable()) {
    return;
  }
  running_ = true;
  started_ = false;
  thread_ = std::thread([this] { run(); });
  while (!started_.load(std::memory_order_acquire)) {
    std::this_thread::yield();
  }
}

void PeriodicLoop::stop() {
  running_ = false;
  if (thread_.joinable()) {
    thread_.join();
  }
}

void PeriodicLoop::run() {
  hal::set_thread_name(options_.name);
  realtime_ = hal::apply_realtime(options_.realtime);
  started_.store(true, std::memory_order_release);

  const auto period =
      core::Nanoseconds(static_cast<std::int64_t>(std::llround(1e9 / options_.rate_hz)));
  DurationHistogram wake;
  DurationHistogram cycle_period;
  DurationHistogram execution;
  LoopTimingStats stats;
  core::Nanoseconds deadline = clock_.now() + period;
  core::Nanoseconds last_start{0};
  int since_publish = 0;

  while (running_.load(std::memory_order_relaxed)) {
    clock_.sleep_until(deadline);
    const core::Nanoseconds start = clock_.now();
    wake.add((start - deadline).count());
    if (last_start.count() != 0) {
      cycle_period.add((start - last_start).count());
    }
    last_start = start;

    body_(start);

    const core::Nanoseconds end = clock_.now();
    execution.add((end - start).count());
    ++stats.cycles;
    deadline += period;
    if (end >= deadline) {
      // Skip every deadline already in the past, counting each as an overrun.
      const auto missed = (end - deadline).count() / period.count() + 1;
      stats.overruns += static_cast<std::uint64_t>(missed);
      deadline += period * missed;
    }
    if (++since_publish >= options_.publish_every) {
      since_publish = 0;
      stats.wake_latency = wake.summary();
      stats.period = cycle_period.summary();
      stats.execution = execution.summary();
      stats_.write(stats);
    }
  }
  stats.wake_latency = wake.summary();
  stats.period = cycle_period.summary();
  stats.execution = execution.summary();
  stats_.write(stats);
}

}  // namespace amr::control
