#include "amr/core/grid.hpp"

#include <cmath>
#include <limits>
#include <string>

namespace amr::core {

Vec2 GridGeometry::world_to_grid(Vec2 world) const noexcept {
  const Vec2 local = inverse_transform_point(origin, world);
  return {local.x / resolution_m, local.y / resolution_m};
}

Vec2 GridGeometry::grid_to_world(Vec2 grid) const noexcept {
  return transform_point(origin, {grid.x * resolution_m, grid.y * resolution_m});
}

Cell GridGeometry::world_to_cell_unchecked(Vec2 world) const noexcept {
  const Vec2 g = world_to_grid(world);
  return {static_cast<int>(std::floor(g.x)), static_cast<int>(std::floor(g.y))};
}

std::optional<Cell> GridGeometry::world_to_cell(Vec2 world) const noexcept {
  const Vec2 g = world_to_grid(world);
  // Compare in floating point first so NaN and far-away points never reach the int cast.
  if (!(g.x >= 0.0 && g.y >= 0.0 && g.x < static_cast<double>(width) &&
        g.y < static_cast<double>(height))) {
    return std::nullopt;
  }
  const Cell c{static_cast<int>(g.x), static_cast<int>(g.y)};
  if (!in_bounds(c)) {
    return std::nullopt;
  }
  return c;
}

Vec2 GridGeometry::cell_center(Cell c) const noexcept {
  return grid_to_world({static_cast<double>(c.x) + 0.5, static_cast<double>(c.y) + 0.5});
}

Status GridGeometry::validate() const {
  if (width <= 0 || height <= 0) {
    return make_error(ErrorCode::invalid_argument, "grid size must be positive, got " +
                                                       std::to_string(width) + " x " +
                                                       std::to_string(height));
  }
  if (!std::isfinite(resolution_m) || resolution_m <= 0.0) {
    return make_error(
        ErrorCode::invalid_argument,
        "grid resolution must be a finite number > 0, got " + std::to_string(resolution_m));
  }
  if (!is_finite(origin)) {
    return make_error(ErrorCode::invalid_argument, "grid origin must be finite");
  }
  return {};
}

bool GridGeometry::same_as(const GridGeometry& other) const noexcept {
  return width == other.width && height == other.height &&
         std::abs(resolution_m - other.resolution_m) <= 1e-9 * resolution_m &&
         std::abs(origin.x - other.origin.x) <= 1e-6 &&
         std::abs(origin.y - other.origin.y) <= 1e-6 &&
         std::abs(origin.yaw - other.origin.yaw) <= 1e-9;
}

}  // namespace amr::core
