#pragma once

#include <atomic>
#include <thread>
#include <vector>

#include "amr/core/vec2.hpp"
#include "amr/costmap/input_signal.hpp"
#include "amr/costmap/layered_costmap.hpp"

namespace amr::tools {

/// amrd --costmap-probe (diagnostics): watches the local costmap's published snapshots and
/// logs one line whenever the cost at any of the given map points changed, stamped with the
/// wall clock (CLOCK_REALTIME) at which this thread read the snapshot:
///   amrd: costmap probe: snapshot V at T ns: C0 C1 ...   (C = cost, -1 outside the window)
/// `amr latency --robot amrd` reads these lines to time cost updates on the real robot path.
/// It is an observer on its own thread: it sleeps on the runner's published() signal (the
/// costmap thread only bumps a futex word), reads snapshots like the planner does and never
/// writes anything the robot uses. Its wake-up and read are part of what it measures. It is
/// the snapshot buffer's second reader next to the planner; with two readers SnapshotBuffer's
/// four slots always leave the compose thread a free one, so it never holds a composition.
class CostmapProbe {
 public:
  CostmapProbe(costmap::LayeredCostmap& costmap, const costmap::InputSignal& published,
               std::vector<core::Vec2> points);
  ~CostmapProbe() { stop(); }
  CostmapProbe(const CostmapProbe&) = delete;
  CostmapProbe& operator=(const CostmapProbe&) = delete;

  void start();
  void stop();

 private:
  void run();

  costmap::LayeredCostmap& costmap_;
  const costmap::InputSignal& published_;
  std::vector<core::Vec2> points_;
  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace amr::tools
