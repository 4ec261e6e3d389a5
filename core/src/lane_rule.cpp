#include "amr/core/lane_rule.hpp"

#include <cmath>

#include "amr/core/angles.hpp"

namespace amr::core {

double lane_pixel_to_rad(std::uint16_t pixel) noexcept {
  return deg_to_rad(static_cast<double>(pixel) * 0.01);
}

std::uint8_t lane_cost(double travel_yaw_rad, double lane_rad, const LaneRule& rule) noexcept {
  const double c = std::cos(travel_yaw_rad - lane_rad);
  if (c >= rule.forward_cos) {
    return rule.cost_with;
  }
  if (c <= rule.backward_cos) {
    return rule.cost_against;
  }
  return rule.cost_across;
}

std::uint8_t lane_pixel_cost(double travel_yaw_rad, std::uint16_t pixel,
                             const LaneRule& rule) noexcept {
  if (pixel > kMaxLanePixel) {
    return kFreeCost;
  }
  return lane_cost(travel_yaw_rad, lane_pixel_to_rad(pixel), rule);
}

}  // namespace amr::core
