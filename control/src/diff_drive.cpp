#include "amr/control/diff_drive.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "amr/core/angles.hpp"

namespace amr::control {

namespace {

double unit_in_motor_rad_s(const config::WheelsConfig& c) {
  if (c.velocity_unit == "0.1rpm") {
    return 0.1 * core::kTwoPi / 60.0;
  }
  if (c.velocity_unit == "counts_per_s") {
    return core::kTwoPi / static_cast<double>(c.encoder_counts_per_rev);
  }
  return core::kTwoPi / 60.0;  // rpm
}

}  // namespace

DiffDrive::DiffDrive(const config::WheelsConfig& config)
    : config_(config), velocity_unit_rad_s_(unit_in_motor_rad_s(config)) {}

WheelSpeeds DiffDrive::to_wheels(const core::Twist2& twist) const noexcept {
  const double half_track = 0.5 * config_.track_width_m;
  return {(twist.v - twist.w * half_track) / config_.radius_m,
          (twist.v + twist.w * half_track) / config_.radius_m};
}

core::Twist2 DiffDrive::to_body(const WheelSpeeds& wheels) const noexcept {
  const double left = wheels.left_rad_s * config_.radius_m;
  const double right = wheels.right_rad_s * config_.radius_m;
  return {0.5 * (left + right), (right - left) / config_.track_width_m};
}

WheelSpeeds DiffDrive::saturate(const WheelSpeeds& wheels) const noexcept {
  const double largest = std::max(std::abs(wheels.left_rad_s), std::abs(wheels.right_rad_s));
  if (largest <= config_.max_wheel_speed_rad_s) {
    return wheels;
  }
  const double scale = config_.max_wheel_speed_rad_s / largest;
  return {wheels.left_rad_s * scale, wheels.right_rad_s * scale};
}

std::int32_t DiffDrive::to_module_velocity(double wheel_rad_s, bool inverted) const noexcept {
  const double motor = wheel_rad_s * config_.gear_ratio * (inverted ? -1.0 : 1.0);
  const double units = std::round(motor / velocity_unit_rad_s_);
  constexpr double kMax = std::numeric_limits<std::int32_t>::max();
  return static_cast<std::int32_t>(std::clamp(units, -kMax, kMax));
}

double DiffDrive::from_module_velocity(std::int32_t value, bool inverted) const noexcept {
  return static_cast<double>(value) * velocity_unit_rad_s_ / config_.gear_ratio *
         (inverted ? -1.0 : 1.0);
}

double DiffDrive::counts_to_wheel_rad(double counts) const noexcept {
  return counts * core::kTwoPi /
         (static_cast<double>(config_.encoder_counts_per_rev) * config_.gear_ratio);
}

}  // namespace amr::control
