#pragma once

// Synthetic costmaps for the planning tests: obstacles with a Nav2-style inflation ring.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "amr/core/cost_values.hpp"
#include "amr/core/grid.hpp"

namespace amr::planning::test {

inline core::Grid<std::uint8_t> free_costmap(int width, int height, double resolution_m,
                                             core::Vec2 origin = {0.0, 0.0}) {
  core::GridGeometry geo;
  geo.width = width;
  geo.height = height;
  geo.resolution_m = resolution_m;
  geo.origin = {origin.x, origin.y, 0.0};
  return core::Grid<std::uint8_t>(geo, core::kFreeCost);
}

/// Marks the world rectangle [x0, x1] x [y0, y1] lethal.
inline void add_box(core::Grid<std::uint8_t>& grid, double x0, double y0, double x1, double y1) {
  const auto& geo = grid.geometry();
  for (int y = 0; y < grid.height(); ++y) {
    for (int x = 0; x < grid.width(); ++x) {
      const core::Vec2 c = geo.cell_center({x, y});
      if (c.x >= x0 && c.x <= x1 && c.y >= y0 && c.y <= y1) {
        grid.at({x, y}) = core::kLethalCost;
      }
    }
  }
}

/// Nav2 inflation: inscribed within `inscribed_m`, then 252 * exp(-k (d - inscribed)) out to
/// `radius_m`. Brute force; fine for test-sized grids.
inline void inflate(core::Grid<std::uint8_t>& grid, double inscribed_m, double radius_m,
                    double scaling = 3.0) {
  const core::Grid<std::uint8_t> source = grid;
  const double res = grid.resolution_m();
  const int r = static_cast<int>(std::ceil(radius_m / res));
  for (int y = 0; y < grid.height(); ++y) {
    for (int x = 0; x < grid.width(); ++x) {
      if (source.at({x, y}) != core::kLethalCost) {
        continue;
      }
      for (int dy = -r; dy <= r; ++dy) {
        for (int dx = -r; dx <= r; ++dx) {
          const core::Cell c{x + dx, y + dy};
          if (!grid.geometry().in_bounds(c) || grid.at(c) == core::kLethalCost) {
            continue;
          }
          const double d = std::hypot(dx, dy) * res;
          if (d > radius_m) {
            continue;
          }
          std::uint8_t cost = core::kInscribedCost;
          if (d > inscribed_m) {
            cost = static_cast<std::uint8_t>(
                std::lround(252.0 * std::exp(-scaling * (d - inscribed_m))));
          }
          grid.at(c) = std::max(grid.at(c), cost);
        }
      }
    }
  }
}

}  // namespace amr::planning::test
