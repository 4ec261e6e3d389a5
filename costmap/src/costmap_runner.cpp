#include "amr/costmap/costmap_runner.hpp"

#include <algorithm>

namespace amr::costmap {

CostmapRunner::CostmapRunner(LayeredCostmap& costmap, core::Clock& clock, double max_rate_hz,
                             double tick_rate_hz)
    : costmap_(costmap),
      clock_(clock),
      min_period_(core::from_seconds(1.0 / max_rate_hz)),
      tick_period_(core::from_seconds(1.0 / tick_rate_hz)) {}

void CostmapRunner::start() {
  if (running_.exchange(true)) {
    return;
  }
  thread_ = std::thread([this] {
    if (thread_start_) {
      thread_start_();
    }
    run();
  });
}

void CostmapRunner::stop() {
  if (!running_.exchange(false)) {
    return;
  }
  costmap_.signal().notify();  // wake the thread so it sees running_ == false
  if (thread_.joinable()) {
    thread_.join();
  }
}

void CostmapRunner::run() {
  InputSignal& signal = costmap_.signal();
  // GCRA: `due` is when the bucket would be empty; composing at t needs t >= due - tolerance.
  const core::Nanoseconds tolerance = min_period_ * (kBurst - 1);
  core::Nanoseconds due = clock_.now();
  while (running_.load(std::memory_order_acquire)) {
    const std::uint32_t seen = signal.count();
    const core::Nanoseconds start = clock_.now();
    const bool fresh = costmap_.update(start);
    compositions_.fetch_add(1, std::memory_order_relaxed);
    if (fresh) {
      published_.notify();
    }
    due = std::max(due, start) + min_period_;
    // Sleep until new input or the tick, then respect the rate cap.
    signal.wait(seen, tick_period_);
    const core::Nanoseconds earliest = due - tolerance;
    if (clock_.now() < earliest && running_.load(std::memory_order_acquire)) {
      clock_.sleep_until(earliest);
    }
  }
}

}  // namespace amr::costmap
