#pragma once
// The robot tests' world: a 6 m x 4 m room (5 cm cells) with walls on the border cells.
#include "amr/comm/ports.hpp"
#include "amr/core/cost_values.hpp"

namespace amr::robot::testing {

inline comm::Grid8Sample room() {
  core::GridGeometry g;
  g.width = 120;
  g.height = 80;
  g.resolution_m = 0.05;
  comm::Grid8Sample m;
  m.grid = core::Grid<std::uint8_t>(g, core::kFreeCost);
  for (int x = 0; x < g.width; ++x) {
    m.grid.at({x, 0}) = m.grid.at({x, g.height - 1}) = core::kLethalCost;
  }
  for (int y = 0; y < g.height; ++y) {
    m.grid.at({0, y}) = m.grid.at({g.width - 1, y}) = core::kLethalCost;
  }
  m.version = 1;
  return m;
}

}  // namespace amr::robot::testing
