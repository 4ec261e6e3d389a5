#pragma once

#include <atomic>
#include <functional>
#include <thread>

#include "amr/core/clock.hpp"
#include "amr/costmap/layered_costmap.hpp"

namespace amr::costmap {

/// The costmap thread: composes when an input arrives (event-driven) and at `tick_rate_hz`
/// without input (so stale fleet poses fade and sensor layers run).
/// Writers only bump the costmap's InputSignal: they never wait for this thread.
///
/// The rate cap is a token bucket (GCRA), not a minimum gap: up to `kBurst` compositions may
/// follow each other at once, and over any longer stretch at most `max_rate_hz` run. So an
/// isolated input (a fleet pose, a grant) is composed as soon as it arrives even when the
/// previous composition (a tick) was a moment ago, while a flood of inputs still cannot make
/// this thread compose faster than the cap.
class CostmapRunner {
 public:
  /// Compositions allowed back to back before the cap spaces them 1 / max_rate_hz apart.
  static constexpr int kBurst = 4;

  CostmapRunner(LayeredCostmap& costmap, core::Clock& clock, double max_rate_hz,
                double tick_rate_hz);
  ~CostmapRunner() { stop(); }
  CostmapRunner(const CostmapRunner&) = delete;
  CostmapRunner& operator=(const CostmapRunner&) = delete;

  /// Before start(): runs first on the runner's own thread (name it, ask for a real-time
  /// priority: the composition root's policy, which this module does not know).
  void on_thread_start(std::function<void()> hook) { thread_start_ = std::move(hook); }
  void start();
  /// Joins the thread (safe to call twice).
  void stop();
  /// Compositions run so far (any thread).
  std::uint64_t compositions() const noexcept {
    return compositions_.load(std::memory_order_relaxed);
  }
  /// Bumped after each composition that published a new snapshot (wait-free for this
  /// thread: one FUTEX_WAKE), so an observer can sleep until one is out instead of polling
  /// (amrd --costmap-probe).
  const InputSignal& published() const noexcept { return published_; }

 private:
  void run();

  LayeredCostmap& costmap_;
  core::Clock& clock_;
  core::Nanoseconds min_period_;
  core::Nanoseconds tick_period_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> compositions_{0};
  InputSignal published_;
  std::function<void()> thread_start_;
  std::thread thread_;
};

}  // namespace amr::costmap
