#pragma once

#include <atomic>

#include "amr/core/seqlock.hpp"
#include "amr/costmap/layer.hpp"

namespace amr::costmap {

/// Lidar obstacles (costmap_2d ObstacleLayer): each beam clears the cells it crosses up to
/// `raytrace_max_range_m` (Bresenham) and marks its end cell lethal when the hit is closer
/// than `max_obstacle_range_m`. Marks persist in the (rolling) window until cleared or scrolled
/// out.
class ObstacleLayer final : public Layer {
 public:
  ObstacleLayer(double max_obstacle_range_m, double raytrace_max_range_m)
      : Layer("obstacle"),
        max_obstacle_range_m_(max_obstacle_range_m),
        raytrace_max_range_m_(raytrace_max_range_m) {}

  /// Input port (one writer thread). Fails for a non-finite sensor pose or ranges / angles of
  /// different lengths; nothing changes then.
  core::Status set_scan(const LaserScan& scan);

  /// Input port (any thread): forget every mark at the next composition (Nav2's
  /// clear-costmap recovery: marks behind a wall the lidar cannot see again never clear).
  void request_clear() noexcept {
    clear_requested_.store(true, std::memory_order_release);
    notify();
  }

  bool body_obstacle() const noexcept override { return true; }
  void update_bounds(const UpdateContext& ctx, CellWindow& bounds) override;
  void update_costs(const UpdateContext& ctx, const CellWindow& window) override;

 private:
  void apply_scan(const UpdateContext& ctx, const LaserScan& scan);
  void trace(int x0, int y0, int x1, int y1, bool mark_end);

  double max_obstacle_range_m_;
  double raytrace_max_range_m_;
  core::TripleBuffer<LaserScan> input_;
  std::atomic<bool> clear_requested_{false};
};

}  // namespace amr::costmap
