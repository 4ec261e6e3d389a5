#pragma once

#include <cstdint>

#include "amr/core/cost_values.hpp"
#include "amr/core/grid.hpp"

namespace amr::localization {

/// The static map AMCL and the ray caster read: a core::Grid of Nav2 cost values, exactly what
/// the costmap's static layer makes of a map_server YAML (trinary: 0 free, 254 occupied,
/// 255 unknown). Graded values (scale mode) count as free below kInscribedCost.
using OccupancyGrid = core::Grid<std::uint8_t>;

/// An obstacle a lidar beam stops at: 253 (inscribed) or 254 (lethal).
constexpr bool is_occupied(std::uint8_t cost) noexcept {
  return cost == core::kLethalCost || cost == core::kInscribedCost;
}
constexpr bool is_unknown(std::uint8_t cost) noexcept {
  return cost == core::kUnknownCost;
}
/// Space a robot may stand in (global localization samples only these cells).
constexpr bool is_free(std::uint8_t cost) noexcept {
  return cost < core::kInscribedCost;
}

}  // namespace amr::localization
