#include "amr/planning/recovery.hpp"

#include <cmath>

#include "amr/core/angles.hpp"

namespace amr::planning {

bool path_blocked(const core::Grid<std::uint8_t>& costs, std::span<const core::Pose2> path,
                  std::size_t from, double lookahead_m, int lethal_cost) noexcept {
  double along = 0.0;
  for (std::size_t k = from; k < path.size(); ++k) {
    if (k > from) {
      along += core::distance(path[k - 1].position(), path[k].position());
      if (along > lookahead_m) {
        break;
      }
    }
    const auto cost = costs.value_at(path[k].position());
    if (!cost || (*cost >= lethal_cost && *cost != 255)) {
      return true;
    }
  }
  return false;
}

std::string_view to_string(NavState state) noexcept {
  switch (state) {
    case NavState::following:
      return "following";
    case NavState::replanning:
      return "replanning";
    case NavState::recovering:
      return "recovering";
    case NavState::failed:
      return "failed: recovery tries used up";
  }
  return "unknown";
}

std::string_view to_string(RecoveryStep step) noexcept {
  switch (step) {
    case RecoveryStep::rotate:
      return "rotate";
    case RecoveryStep::back_up:
      return "back up";
    case RecoveryStep::wait:
      return "wait";
  }
  return "unknown";
}

RecoverySupervisor::RecoverySupervisor(const config::PlannerConfig::Recovery& params,
                                       double progress_reset_m)
    : params_(params), progress_reset_m_(progress_reset_m) {}

void RecoverySupervisor::reset() noexcept {
  state_ = NavState::following;
  next_step_ = 0;
  tries_ = 0;
  follow_anchor_valid_ = false;
  fresh_plan_ = false;
}

void RecoverySupervisor::enter_replanning(NavDecision& d) {
  state_ = NavState::replanning;
  d.request_replan = true;
  follow_anchor_valid_ = false;
}

void RecoverySupervisor::start_step(const NavTick& tick, NavDecision& d) {
  if (tries_ >= params_.max_tries) {
    state_ = NavState::failed;
    return;
  }
  ++tries_;
  step_ = static_cast<RecoveryStep>(next_step_);
  next_step_ = (next_step_ + 1) % 3;
  state_ = NavState::recovering;
  step_start_s_ = tick.time_s;
  step_start_pose_ = tick.pose;
  rotated_rad_ = 0.0;
  last_yaw_ = tick.pose.yaw;
  (void)d;
}

NavDecision RecoverySupervisor::update(const NavTick& tick) {
  NavDecision d;
  switch (state_) {
    case NavState::following:
      if (tick.path_blocked || tick.dwa == DwaStatus::no_admissible_trajectory) {
        if (fresh_plan_) {
          start_step(tick, d);
        } else {
          enter_replanning(d);
        }
        break;
      }
      if (!follow_anchor_valid_) {
        follow_start_ = tick.pose;
        follow_anchor_valid_ = true;
      } else if (tries_ > 0 && core::distance(tick.pose.position(), follow_start_.position()) >=
                                   progress_reset_m_) {
        tries_ = 0;  // the plan works: later trouble gets a fresh set of tries
        next_step_ = 0;
      }
      if (follow_anchor_valid_ &&
          core::distance(tick.pose.position(), follow_start_.position()) >= progress_reset_m_) {
        fresh_plan_ = false;
      }
      break;
    case NavState::replanning:
      if (tick.replan) {
        if (*tick.replan == PlanStatus::ok) {
          state_ = NavState::following;
          fresh_plan_ = true;
        } else {
          start_step(tick, d);
        }
      }
      break;
    case NavState::recovering: {
      const double elapsed = tick.time_s - step_start_s_;
      bool done = false;
      switch (step_) {
        case RecoveryStep::rotate:
          rotated_rad_ += std::abs(core::shortest_angular_distance(last_yaw_, tick.pose.yaw));
          last_yaw_ = tick.pose.yaw;
          done = rotated_rad_ >= params_.rotate_angle_rad ||
                 elapsed > 2.0 * params_.rotate_angle_rad / params_.rotate_speed_rad_s + 1.0;
          d.cmd = {0.0, params_.rotate_speed_rad_s};
          break;
        case RecoveryStep::back_up:
          done = tick.rear_blocked ||
                 core::distance(tick.pose.position(), step_start_pose_.position()) >=
                     params_.backup_distance_m ||
                 elapsed > 2.0 * params_.backup_distance_m / params_.backup_speed_m_s + 1.0;
          d.cmd = {-params_.backup_speed_m_s, 0.0};
          break;
        case RecoveryStep::wait:
          done = elapsed >= params_.wait_s;
          break;
      }
      if (done) {
        d.cmd = {};
        enter_replanning(d);
      }
      break;
    }
    case NavState::failed:
      break;
  }
  d.state = state_;
  d.step = step_;
  d.tries = tries_;
  d.use_dwa = state_ == NavState::following;
  if (state_ == NavState::failed || state_ == NavState::replanning) {
    d.cmd = {};
  }
  return d;
}

}  // namespace amr::planning
