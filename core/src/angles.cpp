#include "amr/core/angles.hpp"

#include <cmath>

namespace amr::core {

double normalize_angle(double angle_rad) noexcept {
  // remainder() gives [-pi, pi]; fold -pi onto +pi so the range is half-open.
  double wrapped = std::remainder(angle_rad, kTwoPi);
  if (wrapped <= -kPi) {
    wrapped += kTwoPi;
  }
  return wrapped;
}

double shortest_angular_distance(double from_rad, double to_rad) noexcept {
  return normalize_angle(to_rad - from_rad);
}

}  // namespace amr::core
