#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "amr/core/pose.hpp"
#include "amr/core/result.hpp"

namespace amr::core {

/// A cell index: column `x` (along the grid's +x axis) and row `y` (along +y).
struct Cell {
  int x = 0;
  int y = 0;
  friend constexpr bool operator==(Cell, Cell) noexcept = default;
};

/// Where a grid lies in the world. Follows map_server / nav_msgs OccupancyGrid: `origin` is
/// the world pose of the outer corner of cell (0, 0) (rows grow along the origin's +y axis,
/// so row 0 is the *bottom* row of a map image); cells are `resolution_m` squares.
struct GridGeometry {
  int width = 0;               ///< cells along x
  int height = 0;              ///< cells along y
  double resolution_m = 0.05;  ///< [m / cell], > 0
  Pose2 origin{};              ///< [m, m, rad] pose of cell (0, 0)'s corner in the world

  std::size_t cell_count() const noexcept {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  }
  bool in_bounds(Cell c) const noexcept {
    return c.x >= 0 && c.y >= 0 && c.x < width && c.y < height;
  }
  /// Row-major: index = y * width + x. Precondition: in_bounds(c).
  std::size_t index(Cell c) const noexcept {
    return static_cast<std::size_t>(c.y) * static_cast<std::size_t>(width) +
           static_cast<std::size_t>(c.x);
  }
  Cell cell_of_index(std::size_t i) const noexcept {
    const auto w = static_cast<std::size_t>(width);
    return {static_cast<int>(i % w), static_cast<int>(i / w)};
  }

  /// World point [m] -> position in cell units in the grid frame (not floored, not checked).
  Vec2 world_to_grid(Vec2 world) const noexcept;
  /// Position in cell units -> world point [m].
  Vec2 grid_to_world(Vec2 grid) const noexcept;
  /// The cell containing a world point, or nullopt outside the grid (or for NaN input).
  std::optional<Cell> world_to_cell(Vec2 world) const noexcept;
  /// The cell containing a world point, without a bounds check (may lie outside).
  Cell world_to_cell_unchecked(Vec2 world) const noexcept;
  /// World position [m] of a cell's centre.
  Vec2 cell_center(Cell c) const noexcept;

  /// Ok when width, height > 0, resolution finite and > 0, origin finite.
  Status validate() const;
  /// Same size, resolution (within 1e-9 relative) and origin (within 1e-6 m, 1e-9 rad).
  bool same_as(const GridGeometry& other) const noexcept;
};

/// A 2D grid of T over a GridGeometry, row-major; layers, masks and the master share it.
template <class T>
class Grid {
 public:
  Grid() = default;
  explicit Grid(GridGeometry geometry, T fill = T{})
      : geometry_(geometry), cells_(geometry.cell_count(), fill) {}

  const GridGeometry& geometry() const noexcept { return geometry_; }
  int width() const noexcept { return geometry_.width; }
  int height() const noexcept { return geometry_.height; }
  double resolution_m() const noexcept { return geometry_.resolution_m; }
  std::size_t size() const noexcept { return cells_.size(); }

  T& operator[](std::size_t i) noexcept { return cells_[i]; }
  const T& operator[](std::size_t i) const noexcept { return cells_[i]; }
  /// Precondition: geometry().in_bounds(c).
  T& at(Cell c) noexcept { return cells_[geometry_.index(c)]; }
  const T& at(Cell c) const noexcept { return cells_[geometry_.index(c)]; }
  /// The value at a world point, or nullopt outside the grid.
  std::optional<T> value_at(Vec2 world) const noexcept {
    const auto c = geometry_.world_to_cell(world);
    if (!c) {
      return std::nullopt;
    }
    return at(*c);
  }

  T* data() noexcept { return cells_.data(); }
  const T* data() const noexcept { return cells_.data(); }
  std::vector<T>& cells() noexcept { return cells_; }
  const std::vector<T>& cells() const noexcept { return cells_; }
  void fill(T value) { std::fill(cells_.begin(), cells_.end(), value); }

  /// Re-anchors the grid in the world without touching the cells (size and resolution stay):
  /// a rolling window that moved reuses its storage instead of allocating a new grid. The
  /// caller says what the cells hold afterwards (e.g. recomposes them). No allocation.
  void set_origin(const Pose2& origin) noexcept { geometry_.origin = origin; }

 private:
  GridGeometry geometry_{};
  std::vector<T> cells_;
};

}  // namespace amr::core
