#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>

#include "amr/config/planner_config.hpp"
#include "amr/core/grid.hpp"
#include "amr/core/pose.hpp"
#include "amr/planning/dwa_planner.hpp"
#include "amr/planning/global_plan.hpp"

namespace amr::planning {

/// True when a plan pose from `from` up to `lookahead_m` along the plan lies on a cell at or
/// above `lethal_cost` (a fleet robot, a new obstacle, a newly prohibited area) or off the map.
bool path_blocked(const core::Grid<std::uint8_t>& costs, std::span<const core::Pose2> path,
                  std::size_t from, double lookahead_m, int lethal_cost = 253) noexcept;

enum class NavState {
  following,   ///< the DWA follows the plan
  replanning,  ///< waiting for a new global plan
  recovering,  ///< running a recovery step (rotate, back up, wait)
  waiting,     ///< every recovery step tried: waiting for the way to clear, re-planning
  failed,      ///< goal unreachable on static data, or its deadline passed; until reset()
};

enum class RecoveryStep { rotate, back_up, wait };

/// Why a goal failed (NavState::failed).
enum class FailReason { none, unreachable, deadline };

std::string_view to_string(NavState state) noexcept;
std::string_view to_string(RecoveryStep step) noexcept;
std::string_view to_string(FailReason reason) noexcept;

/// What happened since the last cycle.
struct NavTick {
  double time_s = 0.0;                 ///< monotonic [s]
  core::Pose2 pose{};                  ///< robot pose
  bool path_blocked = false;           ///< see path_blocked()
  DwaStatus dwa = DwaStatus::ok;       ///< the local planner's last status
  std::optional<PlanStatus> replan{};  ///< result of the replan asked for, once it ran
  bool rear_blocked = false;           ///< backing up would collide: cut the step short
  /// The robot stands still on purpose (waiting for a region, at the stand-in of an occupied
  /// goal): the progress checker does not count this time.
  bool holding = false;
  /// The heading [rad] a rotate step should turn towards (the path ahead, or the lane the
  /// robot stands on); none: turn counter-clockwise.
  std::optional<double> preferred_yaw{};
  /// The goal cannot be reached on the static map with keep-outs and lanes (robots and
  /// sensed obstacles left out): fail at once.
  bool goal_unreachable = false;
  bool deadline_passed = false;  ///< the goal's deadline passed: fail
};

struct NavDecision {
  NavState state = NavState::following;
  bool request_replan = false;  ///< plan again now (once per request)
  bool use_dwa = true;          ///< drive with the DWA command; else with `cmd`
  core::Twist2 cmd{};           ///< recovery motion when !use_dwa
  RecoveryStep step = RecoveryStep::rotate;
  int tries = 0;       ///< recovery steps started since the last good plan
  bool stuck = false;  ///< this cycle the progress checker found no progress
  FailReason fail = FailReason::none;
};

/// Nav2's SimpleProgressChecker: progress means moving `radius_m` from where the robot was
/// when the check last passed, within `allowance_s`. Pure logic, no allocation.
class ProgressChecker {
 public:
  ProgressChecker(double radius_m, double allowance_s)
      : radius_m_(radius_m), allowance_s_(allowance_s) {}
  /// False once the robot has not made progress for the allowance (then re-arms).
  bool check(const core::Pose2& pose, double time_s) noexcept;
  void reset() noexcept { armed_ = false; }

 private:
  double radius_m_;
  double allowance_s_;
  bool armed_ = false;
  core::Pose2 anchor_{};
  double anchor_s_ = 0.0;
};

/// Replanning and recovery as a small state machine (pure logic, no allocation).
///
/// following --(path blocked | DWA: no admissible trajectory | no progress)--> replanning
/// replanning --(plan ok)--> following; --(plan failed)--> recovering (next step of
///   rotate, back up, wait, rotate, ...) --(step done)--> replanning
/// A fresh plan the DWA cannot follow (trouble before any progress) counts as a try too.
/// After `max_tries` steps without a plan the DWA could follow: waiting (wait steps with a
/// re-plan after each, a back-up every third, a rotation every sixth), for as long as it
/// takes: in a fleet a blocked route is temporary. Only goal_unreachable or deadline_passed
/// fail the goal. A try counter resets once the robot has followed a plan for
/// `progress_reset_m`. Rotations turn towards NavTick::preferred_yaw.
class RecoverySupervisor {
 public:
  RecoverySupervisor(const config::PlannerConfig::Recovery& params,
                     const config::PlannerConfig::ProgressChecker& progress,
                     double progress_reset_m = 0.5);
  explicit RecoverySupervisor(const config::PlannerConfig::Recovery& params,
                              double progress_reset_m = 0.5)
      : RecoverySupervisor(params, config::PlannerConfig::ProgressChecker{}, progress_reset_m) {}

  NavDecision update(const NavTick& tick);
  void reset() noexcept;
  NavState state() const noexcept { return state_; }
  int tries() const noexcept { return tries_; }
  /// Times the progress checker fired since construction (a statistic).
  std::uint64_t stuck_count() const noexcept { return stuck_count_; }

 private:
  void start_step(const NavTick& tick, NavDecision& d);
  void enter_replanning(NavDecision& d);
  void on_trouble(const NavTick& tick, NavDecision& d);

  config::PlannerConfig::Recovery params_;
  ProgressChecker progress_;
  double progress_reset_m_;
  NavState state_ = NavState::following;
  RecoveryStep step_ = RecoveryStep::rotate;
  FailReason fail_ = FailReason::none;
  int next_step_ = 0;
  int tries_ = 0;
  std::uint64_t waits_ = 0;  ///< wait-phase steps started (picks back-ups and rotations)
  std::uint64_t stuck_count_ = 0;
  double step_start_s_ = 0.0;
  core::Pose2 step_start_pose_{};
  double rotated_rad_ = 0.0;
  double last_yaw_ = 0.0;
  double rotate_sign_ = 1.0;
  std::optional<double> rotate_target_{};
  core::Pose2 follow_start_{};
  bool follow_anchor_valid_ = false;
  bool fresh_plan_ = false;  ///< following a new plan that has not yet made progress
};

}  // namespace amr::planning
