#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <vector>

#include "amr/core/seqlock.hpp"
#include "amr/costmap/layer.hpp"

namespace amr::costmap {

/// The paper's fleet layer: every other robot's latest pose is a lethal disc of its radius
/// plus a bell-shaped cost around it, cost(d) = 252 * exp(-k * (d - r)^2) for
/// r < d <= r + `inflation_radius_m` (d from the robot's centre, k = cost_scaling_factor).
/// This robot (UpdateContext::robot.id) is never drawn.
///
/// Stale poses fade out: a pose older than `stale_timeout_s` (by the costmap clock) has all
/// its costs scaled down linearly over the next `fade_s` seconds (in kFadeSteps steps, so a
/// fading robot is redrawn a bounded number of times), then it is removed. With fade_s = 0
/// it vanishes at the timeout. A new pose from the robot brings it back at full cost.
class FleetLayer final : public Layer {
 public:
  /// A site's whole fleet (the scale issue's 100 robots, with room): a robot far outside the
  /// window costs one seqlock read and a bounds test per update (bench_costmap
  /// BM_ComposeFleet). Ids are not recycled while the layer lives.
  static constexpr std::size_t kMaxRobots = 256;
  static constexpr int kFadeSteps = 16;

  FleetLayer(double inflation_radius_m, double cost_scaling_factor, double stale_timeout_s)
      : FleetLayer(inflation_radius_m, cost_scaling_factor, stale_timeout_s, 0.0) {}
  FleetLayer(double inflation_radius_m, double cost_scaling_factor, double stale_timeout_s,
             double fade_s)
      : Layer("fleet"),
        inflation_radius_m_(inflation_radius_m),
        cost_scaling_factor_(cost_scaling_factor),
        stale_timeout_(core::from_seconds(stale_timeout_s)),
        fade_(core::from_seconds(fade_s)) {}

  /// Input port (one writer thread, e.g. the `/multi_robot` listener): a robot's pose. Fails
  /// for an empty id, a non-finite pose, a radius not in (0, 10] m, or more than kMaxRobots
  /// ids; the robot's previous pose stays in force.
  core::Status set_robot_pose(const RobotPose& pose);

  /// Cost at distance d [m] from the centre of a robot of radius r [m] (fresh pose).
  std::uint8_t cost_at(double d_m, double radius_m) const noexcept;
  /// How much of its cost a pose of this age keeps, in steps of 1 / kFadeSteps: kFadeSteps
  /// up to the stale timeout, then decreasing to 0 (removed) at timeout + fade.
  int fade_level(core::Nanoseconds age) const noexcept;
  /// cost_at() scaled for a fade level (rounded to nearest; 0 at level 0).
  std::uint8_t faded_cost_at(double d_m, double radius_m, int level) const noexcept;

  void update_bounds(const UpdateContext& ctx, CellWindow& bounds) override;
  void update_costs(const UpdateContext& ctx, const CellWindow& window) override;

 private:
  struct Drawn {
    bool active = false;
    int level = 0;  ///< fade level drawn (kFadeSteps = full cost)
    CellWindow box{};
    RobotPose pose{};
  };
  CellWindow box_of(const core::GridGeometry& g, const RobotPose& p) const noexcept;

  double inflation_radius_m_;
  double cost_scaling_factor_;
  core::Nanoseconds stale_timeout_;
  core::Nanoseconds fade_;
  std::array<core::SeqLock<RobotPose>, kMaxRobots> slots_;
  std::atomic<std::size_t> slot_count_{0};
  std::vector<RobotId> writer_ids_;        ///< writer thread only
  std::array<Drawn, kMaxRobots> drawn_{};  ///< compose thread only
  core::GridGeometry last_window_{};
};

}  // namespace amr::costmap
