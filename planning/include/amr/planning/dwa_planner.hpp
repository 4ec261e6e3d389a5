#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "amr/config/dwa_config.hpp"
#include "amr/core/grid.hpp"
#include "amr/core/lane_rule.hpp"
#include "amr/core/pose.hpp"
#include "amr/planning/dwa_window.hpp"

namespace amr::planning {

/// Outcome of one DWA cycle.
enum class DwaStatus {
  ok,                        ///< cmd follows the best admissible trajectory
  goal_reached,              ///< within xy and yaw goal tolerance; cmd brakes to a stop
  no_admissible_trajectory,  ///< every sample was rejected; cmd brakes; see rejections
  empty_path,                ///< no global plan pose lies in the costmap
  pose_outside_costmap,      ///< the robot is not in the local costmap
  invalid_input,             ///< non-finite pose / velocity, or no costmap
};

/// Why one sampled trajectory was rejected.
enum class Rejection {
  collision,     ///< the footprint meets a lethal cell or the centre an inscribed one
  off_map,       ///< the trajectory leaves the costmap
  unknown,       ///< the centre crosses unknown space
  unreachable,   ///< its end cannot reach the path / goal through free space
  not_moving,    ///< slower than trans_stopped_velocity and min_speed_theta
  against_lane,  ///< its centre travels against a lane (DwaInput::lanes)
};
inline constexpr std::size_t kRejectionCount = 6;

std::string_view to_string(DwaStatus status) noexcept;
std::string_view to_string(Rejection reason) noexcept;

/// The critic terms of one trajectory, unscaled: costs 0..252, distances [m], angles [rad].
struct CriticTerms {
  double obstacle = 0.0;        ///< highest footprint cost along the trajectory
  double path_distance = 0.0;   ///< [m] from the end to the path (grid distance)
  double path_align = 0.0;      ///< [m] from the forward point to the path
  double goal_distance = 0.0;   ///< [m] from the end to the local goal
  double goal_align = 0.0;      ///< [m] from the forward point to the local goal
  double oscillation = 0.0;     ///< 1 when it reverses the recent direction of motion
  double prefer_forward = 0.0;  ///< 1 when driving backwards
  double rotate_to_goal = 0.0;  ///< [rad] yaw error at the end, near the goal only
  double lane = 0.0;            ///< highest lane cost along the trajectory (with DwaInput::lanes)
};

struct DwaInput {
  core::Pose2 pose{};                               ///< robot pose in the costmap frame
  core::Twist2 velocity{};                          ///< current (measured) velocity
  const core::Grid<std::uint8_t>* costs = nullptr;  ///< local costmap window
  std::span<const core::Pose2> path{};  ///< global plan in the costmap frame; back() = goal
  /// Optional lane mask (directions, any geometry in the same frame). `costs` is then the
  /// heading-free grid (CostmapSnapshot::heading_free_costs): each trajectory's centre cells
  /// are priced by `lane_rule` along that trajectory's own direction of travel (backwards
  /// when reversing). A turn on the spot travels nowhere and pays nothing, so a robot turned
  /// against its lane (after a recovery, at a corner) can always turn back, where pricing
  /// from its current yaw made its own cell lethal; travelling against a lane rejects.
  const core::Grid<std::uint16_t>* lanes = nullptr;
  core::LaneRule lane_rule{};
};

struct DwaResult {
  DwaStatus status = DwaStatus::invalid_input;
  core::Twist2 cmd{};          ///< velocity command for the next control period
  double score = 0.0;          ///< total cost of the chosen trajectory
  CriticTerms terms{};         ///< its unscaled critic terms
  VelocityRange v_window{};    ///< the dynamic window [m/s]
  VelocityRange w_window{};    ///< [rad/s]
  std::size_t evaluated = 0;   ///< trajectories sampled
  std::size_t admissible = 0;  ///< trajectories that passed every check
  std::array<std::size_t, kRejectionCount> rejected{};  ///< by reason
  bool near_goal = false;  ///< rotate-to-goal phase (within xy_goal_tolerance)
  /// Turning in place to a heading from which the robot can move (see DwaPlanner): no
  /// trajectory with translation was admissible from the current heading.
  bool turning_to_free_heading = false;

  std::size_t rejected_for(Rejection r) const noexcept {
    return rejected[static_cast<std::size_t>(r)];
  }
  /// The most frequent rejection reason (collision when none).
  Rejection main_rejection() const noexcept;
};

/// Human-readable account of a result ("no admissible trajectory: 380 of 400 collide, ...").
/// Allocates: for logs and tools, not the control path.
std::string describe(const DwaResult& result);

/// Dynamic Window Approach local planner with Nav2 DWB / ROS dwa_local_planner semantics.
///
/// Each cycle: dynamic window from the current velocity and the acceleration limits over one
/// control period (1 / controller_frequency); vx_samples x vth_samples constant-velocity
/// trajectories simulated over sim_time in steps of sim_granularity [m] /
/// angular_sim_granularity [rad]; each scored by the critics (see CriticTerms) with the
/// configured scales; the cheapest admissible one wins. Path / goal distances are grid
/// distances (4-connected wavefront through non-inscribed cells, as dwa_local_planner's
/// MapGrid) from the path part inside the window and from the local goal (the plan pose
/// forward_prune_distance along the plan, or the last inside the window). Within xy_goal_tolerance
/// of the final goal (latched until the goal changes) the robot brakes its translation and rotates
/// to the goal yaw.
///
/// When only turns in place are admissible (the robot faces into something, typically at the
/// mouth of a passage a little wider than itself, approached at an angle, where every arc from
/// the current heading clips the corner), the plain critics keep it facing the plan and it
/// never moves. Then the planner looks for the heading, within +-3 rad in 0.2 rad steps, from
/// which the best trajectory with translation exists (simulated from rest, scored by the same
/// critics), turns to it in place and commits to the turn; for 2 s after it, a trajectory with
/// translation is preferred to a turn back. Like Nav2's rotation shim, but to a heading the
/// trajectory checks found free, not only to the path's direction.
///
/// compute() is part of the planning loop: after the first cycle on a costmap of a given size
/// and resolution it allocates nothing and takes no lock. Not thread-safe: one per thread.
class DwaPlanner {
 public:
  /// `robot_radius_m`: the circular footprint (costmap.robot_radius_m).
  DwaPlanner(const config::DwaConfig& params, double robot_radius_m);

  /// Takes effect at the next compute(). No allocation.
  void set_params(const config::DwaConfig& params) noexcept;
  const config::DwaConfig& params() const noexcept { return params_; }

  DwaResult compute(const DwaInput& input);

  /// Forgets the oscillation memory and the goal latch (new goal, after a recovery).
  void reset() noexcept;

  /// Limits of the two axes from the current parameters.
  AxisLimits linear_limits() const noexcept;
  AxisLimits angular_limits() const noexcept;

 private:
  struct Sample {
    double v = 0.0;
    double w = 0.0;
  };

  void prepare_footprint(double resolution_m);
  void prepare_maps(const DwaInput& input, std::size_t first, std::size_t local_goal);
  void wavefront(const core::Grid<std::uint8_t>& costs, std::vector<std::uint16_t>& dist,
                 std::size_t seeds);
  int footprint_cost(const core::Grid<std::uint8_t>& costs, core::Cell c) const noexcept;
  int ring_lethal_count(const core::Grid<std::uint8_t>& costs, core::Cell c) const noexcept;
  /// footprint_cost, memoised per cell for the current cycle (trajectories share cells).
  int cached_footprint_cost(const core::Grid<std::uint8_t>& costs, core::Cell c) const noexcept;
  /// Simulates and scores one sample; false (and the reason counted) when it is rejected.
  bool score(const DwaInput& input, Sample s, bool near_goal, bool align, const core::Pose2& goal,
             DwaResult& result, double& total, CriticTerms& terms) const;
  double oscillation_term(Sample s) const noexcept;
  /// The heading with the best admissible trajectory with translation from rest (see above).
  std::optional<double> free_heading(const DwaInput& input, bool align,
                                     const core::Pose2& goal) const;
  /// Applies a committed turn to a free heading to `result`; false when there is none (any
  /// more: reached, timed out, or the robot moved).
  bool continue_turn(const DwaInput& input, DwaResult& result);
  void remember_motion(const core::Pose2& pose, Sample chosen) noexcept;

  config::DwaConfig params_;
  double robot_radius_m_;
  double footprint_resolution_m_ = -1.0;
  std::vector<core::Cell> ring_;          ///< footprint perimeter offsets [cells]
  std::vector<std::uint16_t> path_dist_;  ///< [cells], kUnreachable when cut off
  std::vector<std::uint16_t> goal_dist_;
  std::vector<std::uint32_t> queue_;
  mutable std::vector<std::uint8_t> footprint_memo_;  ///< per cell, valid when stamped
  mutable std::vector<std::uint32_t> footprint_stamp_;
  std::uint32_t cycle_ = 0;
  // Oscillation memory (DWB): the last commanded directions, and where the last reversal
  // happened; another reversal is penalised until the robot moved or turned away from it.
  int v_sign_ = 0;
  int w_sign_ = 0;
  core::Pose2 flip_pose_{};
  bool flip_active_ = false;
  // Escape from an inscribed start: set per cycle by compute().
  bool trapped_ = false;
  core::Vec2 away_{};       ///< [cells] away from the lethal cells under the footprint's ring
  int trapped_lethal_ = 0;  ///< lethal cells under the ring at the start
  // Goal latch (dwa_local_planner's latch_xy_goal_tolerance).
  bool latched_ = false;
  core::Pose2 latched_goal_{};
  // Turn to a free heading (see above).
  std::optional<double> turn_to_;
  core::Vec2 turn_origin_{};
  int turn_cycles_ = 0;
  int prefer_translation_cycles_ = 0;
};

}  // namespace amr::planning
