#pragma once

#include <cstdint>

#include "amr/core/cost_values.hpp"

namespace amr::core {

/// Lane-mask pixel value meaning "no lane here" (16-bit lane PNG, see DESIGN.md).
inline constexpr std::uint16_t kNoLane = 65535;
/// Largest valid lane pixel: directions are hundredths of a degree, 0..35999.
inline constexpr std::uint16_t kMaxLanePixel = 35999;

/// The paper's Algorithm 1 (lane filter) with its thresholds and costs as parameters.
/// Defaults are the paper's: c = cos(travel - lane); c >= 0.4 -> 0; c <= -0.4 -> 254; else 128.
struct LaneRule {
  double forward_cos = 0.4;    ///< at or above: travelling with the lane
  double backward_cos = -0.4;  ///< at or below: travelling against the lane
  std::uint8_t cost_with = kFreeCost;
  std::uint8_t cost_across = 128;
  std::uint8_t cost_against = kLethalCost;
};

/// Lane direction [rad] of a valid lane pixel (hundredths of a degree, counter-clockwise
/// from +x). Precondition: pixel <= kMaxLanePixel.
double lane_pixel_to_rad(std::uint16_t pixel) noexcept;

/// Cost of travelling with heading `travel_yaw_rad` on a lane pointing `lane_rad`.
/// Used with the robot's yaw by the lane filter layer and with an edge's direction by the
/// lane-aware global planner: one rule for both.
std::uint8_t lane_cost(double travel_yaw_rad, double lane_rad, const LaneRule& rule) noexcept;

/// The same for a raw lane pixel; kNoLane (or any invalid pixel) costs nothing.
std::uint8_t lane_pixel_cost(double travel_yaw_rad, std::uint16_t pixel,
                             const LaneRule& rule) noexcept;

}  // namespace amr::core
