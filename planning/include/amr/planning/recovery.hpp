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
  recovering,  ///< running a recovery step
  failed,      ///< every try used up; reported, stays until reset()
};

enum class RecoveryStep { rotate, back_up, wait };

std::string_view to_string(NavState state) noexcept;
std::string_view to_string(RecoveryStep step) noexcept;

/// What happened since the last cycle.
struct NavTick {
  double time_s = 0.0;                 ///< monotonic [s]
  core::Pose2 pose{};                  ///< robot pose
  bool path_blocked = false;           ///< see path_blocked()
  DwaStatus dwa = DwaStatus::ok;       ///< the local planner's last status
  std::optional<PlanStatus> replan{};  ///< result of the replan asked for, once it ran
  bool rear_blocked = false;           ///< backing up would collide: cut the step short
};

struct NavDecision {
  NavState state = NavState::following;
  bool request_replan = false;  ///< plan again now (once per request)
  bool use_dwa = true;          ///< drive with the DWA command; else with `cmd`
  core::Twist2 cmd{};           ///< recovery motion when !use_dwa
  RecoveryStep step = RecoveryStep::rotate;
  int tries = 0;  ///< recovery steps started since the last good plan
};

/// Replanning and bounded recovery as a small state machine (pure logic, no allocation).
///
/// following --(path blocked | DWA: no admissible trajectory)--> replanning
/// replanning --(plan ok)--> following; --(plan failed)--> recovering (next step of
///   rotate, back up, wait, rotate, ...) --(step done)--> replanning
/// A fresh plan the DWA cannot follow (trouble before any progress) counts as failed too.
/// After `max_tries` recovery steps without a plan the DWA could follow: failed.
/// A try counter resets once the robot has followed a plan for `progress_reset_m`.
class RecoverySupervisor {
 public:
  explicit RecoverySupervisor(const config::PlannerConfig::Recovery& params,
                              double progress_reset_m = 0.5);

  NavDecision update(const NavTick& tick);
  void reset() noexcept;
  NavState state() const noexcept { return state_; }
  int tries() const noexcept { return tries_; }

 private:
  void start_step(const NavTick& tick, NavDecision& d);
  void enter_replanning(NavDecision& d);

  config::PlannerConfig::Recovery params_;
  double progress_reset_m_;
  NavState state_ = NavState::following;
  RecoveryStep step_ = RecoveryStep::rotate;
  int next_step_ = 0;
  int tries_ = 0;
  double step_start_s_ = 0.0;
  core::Pose2 step_start_pose_{};
  double rotated_rad_ = 0.0;
  double last_yaw_ = 0.0;
  core::Pose2 follow_start_{};
  bool follow_anchor_valid_ = false;
  bool fresh_plan_ = false;  ///< following a new plan that has not yet made progress
};

}  // namespace amr::planning
