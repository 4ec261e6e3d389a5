#include "amr/control/twist_limiter.hpp"

#include <algorithm>
#include <cmath>

namespace amr::control {

double ramp_toward(double current, double target, double accel, double decel,
                   double dt_s) noexcept {
  const double delta = target - current;
  // Speeding up means moving away from zero in the same direction as the current motion.
  const bool speeding_up = (current >= 0.0 && delta > 0.0) || (current <= 0.0 && delta < 0.0);
  const double limit = (speeding_up ? accel : decel) * dt_s;
  // Crossing zero: decelerate to zero first, then accelerate on the other side.
  if (!speeding_up && std::abs(delta) > std::abs(current) && current != 0.0) {
    const double to_zero = std::abs(current);
    if (to_zero >= limit) {
      return current - std::copysign(limit, current);
    }
    const double remaining_time = dt_s - to_zero / decel;
    const double beyond = std::min(std::abs(target), accel * remaining_time);
    return std::copysign(beyond, target);
  }
  return current + std::clamp(delta, -limit, limit);
}

core::Twist2 TwistLimiter::step(const core::Twist2& target, double dt_s) noexcept {
  if (!(dt_s > 0.0)) {
    return current_;
  }
  const double v_target =
      std::isfinite(target.v) ? std::clamp(target.v, config_.min_vel_x, config_.max_vel_x) : 0.0;
  const double w_target = std::isfinite(target.w)
                              ? std::clamp(target.w, -config_.max_vel_theta, config_.max_vel_theta)
                              : 0.0;

  double v_next = ramp_toward(current_.v, v_target, config_.acc_lim_x, config_.decel_lim_x, dt_s);
  if (config_.jerk_lim_x > 0.0) {
    // Limit the change of acceleration; never let the jerk limit overshoot the ramp's target.
    const double wanted_accel = (v_next - current_.v) / dt_s;
    const double max_change = config_.jerk_lim_x * dt_s;
    const double accel =
        std::clamp(wanted_accel, linear_accel_ - max_change, linear_accel_ + max_change);
    const double jerk_limited = current_.v + accel * dt_s;
    // Arriving at the target: stop there rather than overshoot while the acceleration unwinds.
    if ((v_target - current_.v) * (v_target - jerk_limited) < 0.0) {
      v_next = v_target;
      linear_accel_ = 0.0;
    } else {
      v_next = jerk_limited;
      linear_accel_ = accel;
    }
  } else {
    linear_accel_ = (v_next - current_.v) / dt_s;
  }
  const double w_next =
      ramp_toward(current_.w, w_target, config_.acc_lim_theta, config_.decel_lim_theta, dt_s);
  current_ = {v_next, w_next};
  return current_;
}

core::Twist2 TwistLimiter::stop_step(double dt_s) noexcept {
  if (!(dt_s > 0.0)) {
    return current_;
  }
  // A controlled stop uses the full deceleration limits: the jerk limit is for comfort, and
  // must not lengthen a stop.
  current_ = {ramp_toward(current_.v, 0.0, config_.acc_lim_x, config_.decel_lim_x, dt_s),
              ramp_toward(current_.w, 0.0, config_.acc_lim_theta, config_.decel_lim_theta, dt_s)};
  linear_accel_ = 0.0;
  return current_;
}

void TwistLimiter::reset(const core::Twist2& current) noexcept {
  current_ = current;
  linear_accel_ = 0.0;
}

}  // namespace amr::control
