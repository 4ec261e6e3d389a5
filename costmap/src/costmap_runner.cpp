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
  thread_ = std::thread([this] { run(); });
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
  core::Nanoseconds last = clock_.now() - min_period_;
  while (running_.load(std::memory_order_acquire)) {
    const std::uint32_t seen = signal.count();
    costmap_.update(clock_.now());
    compositions_.fetch_add(1, std::memory_order_relaxed);
    last = clock_.now();
    // Sleep until new input or the tick, then respect the rate cap.
    signal.wait(seen, tick_period_);
    const core::Nanoseconds earliest = last + min_period_;
    if (clock_.now() < earliest && running_.load(std::memory_order_acquire)) {
      clock_.sleep_until(earliest);
    }
  }
}

}  // namespace amr::costmap
