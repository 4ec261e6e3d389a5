#pragma once

#include <numbers>

namespace amr::core {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2.0 * std::numbers::pi;

/// Wraps an angle [rad] into (-pi, pi].
double normalize_angle(double angle_rad) noexcept;

/// Signed shortest rotation [rad] from `from_rad` to `to_rad`, in (-pi, pi].
/// normalize_angle(from_rad + result) == normalize_angle(to_rad).
double shortest_angular_distance(double from_rad, double to_rad) noexcept;

constexpr double deg_to_rad(double deg) noexcept {
  return deg * (kPi / 180.0);
}
constexpr double rad_to_deg(double rad) noexcept {
  return rad * (180.0 / kPi);
}

}  // namespace amr::core
