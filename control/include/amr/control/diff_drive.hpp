#pragma once

#include <cstdint>

#include "amr/config/wheels_config.hpp"
#include "amr/core/pose.hpp"

namespace amr::control {

/// Wheel angular speeds [rad/s] at the wheel (after the gearbox), positive = robot forward.
struct WheelSpeeds {
  double left_rad_s = 0.0;
  double right_rad_s = 0.0;
};

/// Differential-drive kinematics and the wheel modules' units.
///
/// Real-time safe: every member function is pure arithmetic (no allocation, no lock).
class DiffDrive {
 public:
  explicit DiffDrive(const config::WheelsConfig& config);

  /// Body twist -> wheel speeds (no saturation).
  WheelSpeeds to_wheels(const core::Twist2& twist) const noexcept;
  /// Wheel speeds -> body twist.
  core::Twist2 to_body(const WheelSpeeds& wheels) const noexcept;
  /// Scales both wheels by one factor so neither exceeds max_wheel_speed_rad_s: the command's
  /// curvature (w / v) is kept, only its speed drops.
  WheelSpeeds saturate(const WheelSpeeds& wheels) const noexcept;

  /// Wheel speed [rad/s] -> the module's target velocity value (0x60FF), sign for mounting.
  std::int32_t to_module_velocity(double wheel_rad_s, bool inverted) const noexcept;
  /// Module velocity value (0x606C) -> wheel speed [rad/s].
  double from_module_velocity(std::int32_t value, bool inverted) const noexcept;
  /// Encoder counts (0x6064, motor side) -> wheel angle [rad].
  double counts_to_wheel_rad(double counts) const noexcept;

  const config::WheelsConfig& config() const noexcept { return config_; }

 private:
  config::WheelsConfig config_;
  double velocity_unit_rad_s_;  // motor rad/s of one module velocity unit
};

}  // namespace amr::control
