#pragma once

namespace amr::planning {

/// Velocity limits of one axis (linear [m/s] or angular [rad/s]).
struct AxisLimits {
  double min = 0.0;    ///< most negative allowed velocity
  double max = 0.0;    ///< most positive allowed velocity
  double acc = 1.0;    ///< magnitude limit while speeding up, > 0
  double decel = 1.0;  ///< magnitude limit while slowing down (towards zero), > 0
};

/// Closed interval of velocities.
struct VelocityRange {
  double lo = 0.0;
  double hi = 0.0;
  /// The velocity in the range nearest zero (the strongest brake allowed).
  double nearest_zero() const noexcept { return lo > 0.0 ? lo : (hi < 0.0 ? hi : 0.0); }
};

/// Velocities reachable from `current` within `dt_s` (decelerating towards zero at `decel`,
/// speeding up away from it at `acc`), intersected with [min, max]. When the current velocity
/// is outside [min, max] (limits lowered by a reload) the reachable value closest to the
/// allowed band is returned alone: the robot brakes as hard as allowed, never harder.
VelocityRange dynamic_window(double current, double dt_s, const AxisLimits& limits) noexcept;

/// True when `next` is reachable from `current` within `dt_s` under `limits` (acceleration
/// part only), with a relative slack of `tolerance` for rounding.
bool respects_acceleration(double current, double next, double dt_s, const AxisLimits& limits,
                           double tolerance = 1e-9) noexcept;

}  // namespace amr::planning
