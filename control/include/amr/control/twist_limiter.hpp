#pragma once

#include "amr/config/control_config.hpp"
#include "amr/core/pose.hpp"

namespace amr::control {

/// Applies the body-twist limits of ControlConfig to a stream of commands, one step per
/// control cycle: velocity bounds, acceleration / deceleration (deceleration applies whenever
/// the magnitude shrinks or the sign flips), and the optional jerk limit on the linear axis.
///
/// This is part of the real-time control loop: no allocation, no lock, no I/O.
class TwistLimiter {
 public:
  explicit TwistLimiter(const config::ControlConfig& config) : config_(config) {}

  /// The next commanded twist toward `target` after `dt_s` seconds (> 0).
  core::Twist2 step(const core::Twist2& target, double dt_s) noexcept;
  /// Ramps toward zero at the deceleration limits, ignoring the jerk limit (stale command,
  /// controlled stop).
  core::Twist2 stop_step(double dt_s) noexcept;
  /// Forgets the ramp state (e.g. after the wheels were stopped by a fault).
  void reset(const core::Twist2& current = {}) noexcept;

  const core::Twist2& current() const noexcept { return current_; }

 private:
  config::ControlConfig config_;
  core::Twist2 current_{};
  double linear_accel_ = 0.0;  // [m/s^2], for the jerk limit
};

/// One axis of the limiter: moves `current` toward `target` by at most accel*dt when the
/// magnitude grows and decel*dt when it shrinks or crosses zero.
double ramp_toward(double current, double target, double accel, double decel, double dt_s) noexcept;

}  // namespace amr::control
