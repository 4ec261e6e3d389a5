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
    case NavState::waiting:
      return "waiting for the way to clear";
    case NavState::failed:
      return "failed";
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

std::string_view to_string(FailReason reason) noexcept {
  switch (reason) {
    case FailReason::none:
      return "none";
    case FailReason::unreachable:
      return "goal unreachable on the static map with keep-outs and lanes";
    case FailReason::deadline:
      return "goal deadline passed";
  }
  return "unknown";
}

bool ProgressChecker::check(const core::Pose2& pose, double time_s) noexcept {
  if (!armed_ || core::distance(pose.position(), anchor_.position()) >= radius_m_) {
    armed_ = true;
    anchor_ = pose;
    anchor_s_ = time_s;
    return true;
  }
  if (time_s - anchor_s_ > allowance_s_) {
    armed_ = false;
    return false;
  }
  return true;
}

RecoverySupervisor::RecoverySupervisor(const config::PlannerConfig::Recovery& params,
                                       const config::PlannerConfig::ProgressChecker& progress,
                                       double progress_reset_m)
    : params_(params),
      progress_(progress.required_movement_radius_m, progress.movement_time_allowance_s),
      progress_reset_m_(progress_reset_m) {}

void RecoverySupervisor::reset() noexcept {
  state_ = NavState::following;
  fail_ = FailReason::none;
  next_step_ = 0;
  tries_ = 0;
  waits_ = 0;
  follow_anchor_valid_ = false;
  fresh_plan_ = false;
  progress_.reset();
}

void RecoverySupervisor::enter_replanning(NavDecision& d) {
  state_ = NavState::replanning;
  d.request_replan = true;
  follow_anchor_valid_ = false;
  progress_.reset();
}

void RecoverySupervisor::on_trouble(const NavTick& tick, NavDecision& d) {
  if (fresh_plan_) {
    start_step(tick, d);
  } else {
    enter_replanning(d);
  }
}

void RecoverySupervisor::start_step(const NavTick& tick, NavDecision& /*d*/) {
  if (tries_ >= params_.max_tries) {
    // Settled into waiting: mostly wait (robots and regions clear up by themselves), with a
    // back-up every third step to open a gap and a rotation every sixth to look around.
    ++waits_;
    step_ = waits_ % 6 == 0 ? RecoveryStep::rotate
                            : (waits_ % 3 == 0 ? RecoveryStep::back_up : RecoveryStep::wait);
    state_ = NavState::waiting;
  } else {
    ++tries_;
    step_ = static_cast<RecoveryStep>(next_step_);
    next_step_ = (next_step_ + 1) % 3;
    state_ = NavState::recovering;
  }
  step_start_s_ = tick.time_s;
  step_start_pose_ = tick.pose;
  rotated_rad_ = 0.0;
  last_yaw_ = tick.pose.yaw;
  rotate_target_ = tick.preferred_yaw;
  rotate_sign_ = 1.0;
  if (tick.preferred_yaw) {
    const double error = core::shortest_angular_distance(tick.pose.yaw, *tick.preferred_yaw);
    // Already facing it: turn the usual way (the step is a look around, not an alignment).
    rotate_sign_ = std::abs(error) < 0.1 ? 1.0 : (error > 0.0 ? 1.0 : -1.0);
    if (std::abs(error) < 0.1) {
      rotate_target_.reset();
    }
  }
}

NavDecision RecoverySupervisor::update(const NavTick& tick) {
  NavDecision d;
  if (state_ != NavState::failed && (tick.goal_unreachable || tick.deadline_passed)) {
    state_ = NavState::failed;
    fail_ = tick.goal_unreachable ? FailReason::unreachable : FailReason::deadline;
  }
  switch (state_) {
    case NavState::following: {
      bool progressing = true;
      if (tick.holding) {
        progress_.reset();
      } else if (!progress_.check(tick.pose, tick.time_s)) {
        progressing = false;
        d.stuck = true;
        ++stuck_count_;
      }
      if (tick.path_blocked || tick.dwa == DwaStatus::no_admissible_trajectory || !progressing) {
        // Standing still without progress is trouble even with a fresh plan: a new plan
        // that leads nowhere would otherwise be re-made for ever.
        if (!progressing) {
          start_step(tick, d);
        } else {
          on_trouble(tick, d);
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
        waits_ = 0;
      }
      if (follow_anchor_valid_ &&
          core::distance(tick.pose.position(), follow_start_.position()) >= progress_reset_m_) {
        fresh_plan_ = false;
      }
      break;
    }
    case NavState::replanning:
      if (tick.replan) {
        if (*tick.replan == PlanStatus::ok) {
          state_ = NavState::following;
          fresh_plan_ = true;
          progress_.reset();
        } else {
          start_step(tick, d);
        }
      }
      break;
    case NavState::recovering:
    case NavState::waiting: {
      const double elapsed = tick.time_s - step_start_s_;
      bool done = false;
      switch (step_) {
        case RecoveryStep::rotate: {
          rotated_rad_ += std::abs(core::shortest_angular_distance(last_yaw_, tick.pose.yaw));
          last_yaw_ = tick.pose.yaw;
          const bool aligned = rotate_target_ && std::abs(core::shortest_angular_distance(
                                                     tick.pose.yaw, *rotate_target_)) < 0.05;
          done = aligned || rotated_rad_ >= params_.rotate_angle_rad ||
                 elapsed > 2.0 * params_.rotate_angle_rad / params_.rotate_speed_rad_s + 1.0;
          d.cmd = {0.0, rotate_sign_ * params_.rotate_speed_rad_s};
          break;
        }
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
  d.fail = fail_;
  d.use_dwa = state_ == NavState::following;
  if (state_ == NavState::failed || state_ == NavState::replanning) {
    d.cmd = {};
  }
  return d;
}

}  // namespace amr::planning
