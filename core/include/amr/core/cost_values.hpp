#pragma once

#include <cstdint>

namespace amr::core {

/// Cost values, Nav2 / costmap_2d convention. The master takes the maximum of the layers
/// unless a layer documents another combination.
inline constexpr std::uint8_t kFreeCost = 0;
inline constexpr std::uint8_t kInscribedCost = 253;  ///< the footprint would touch an obstacle
inline constexpr std::uint8_t kLethalCost = 254;     ///< an obstacle (or forbidden) cell
inline constexpr std::uint8_t kUnknownCost = 255;

}  // namespace amr::core
