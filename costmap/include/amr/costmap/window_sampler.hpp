#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "amr/core/grid.hpp"
#include "amr/costmap/layer_grid.hpp"

namespace amr::costmap {

/// Maps window cells to the cells of a world-referenced source grid (static map, mask, lane
/// mask) by each window cell's centre. When both grids share resolution and yaw and their
/// origins differ by whole cells (the usual case: local window on the map's cell lattice, or
/// the global costmap on the map itself) the mapping is an integer offset per row.
class WindowSampler {
 public:
  WindowSampler(const core::GridGeometry& window, const core::GridGeometry& source) noexcept;

  /// Calls f(x, y, source_index) for each window cell in `w` that lies on the source grid and
  /// outside(x, y) for the others. Real-time: no allocation.
  template <class Inside, class Outside>
  void for_each(const CellWindow& w, Inside&& inside, Outside&& outside) const {
    for (int y = w.y0; y < w.y1; ++y) {
      for (int x = w.x0; x < w.x1; ++x) {
        int sx = 0;
        int sy = 0;
        if (aligned_) {
          sx = x + dx_;
          sy = y + dy_;
        } else {
          const core::Cell c = source_.world_to_cell_unchecked(window_.cell_center({x, y}));
          sx = c.x;
          sy = c.y;
        }
        if (sx >= 0 && sy >= 0 && sx < source_.width && sy < source_.height) {
          inside(x, y,
                 static_cast<std::size_t>(sy) * static_cast<std::size_t>(source_.width) +
                     static_cast<std::size_t>(sx));
        } else {
          outside(x, y);
        }
      }
    }
  }

  /// Run-wise form for filling a LayerGrid over `w`: inside(dst, source_index, n) for n
  /// consecutive window cells mapping to n consecutive source cells, outside(dst, n) for cells
  /// off the source grid. Aligned grids give whole runs; otherwise runs of one cell.
  template <class Inside, class Outside>
  void fill_runs(LayerGrid& grid, const CellWindow& w, Inside&& inside, Outside&& outside) const {
    grid.for_each_run(w, [&](int y, int x, std::uint8_t* dst, int n) {
      if (!aligned_) {
        for (int i = 0; i < n; ++i) {
          const core::Cell c = source_.world_to_cell_unchecked(window_.cell_center({x + i, y}));
          if (c.x >= 0 && c.y >= 0 && c.x < source_.width && c.y < source_.height) {
            inside(dst + i, index_of(c.x, c.y), 1);
          } else {
            outside(dst + i, 1);
          }
        }
        return;
      }
      const int sy = y + dy_;
      if (sy < 0 || sy >= source_.height) {
        outside(dst, n);
        return;
      }
      const int sx0 = x + dx_;
      const int lead = std::clamp(-sx0, 0, n);                   // cells left of the source
      const int end = std::clamp(source_.width - sx0, lead, n);  // first cell right of it
      if (lead > 0) {
        outside(dst, lead);
      }
      if (end > lead) {
        inside(dst + lead, index_of(sx0 + lead, sy), end - lead);
      }
      if (n > end) {
        outside(dst + end, n - end);
      }
    });
  }

 private:
  std::size_t index_of(int sx, int sy) const noexcept {
    return static_cast<std::size_t>(sy) * static_cast<std::size_t>(source_.width) +
           static_cast<std::size_t>(sx);
  }
  core::GridGeometry window_;
  core::GridGeometry source_;
  bool aligned_ = false;
  int dx_ = 0;
  int dy_ = 0;
};

inline WindowSampler::WindowSampler(const core::GridGeometry& window,
                                    const core::GridGeometry& source) noexcept
    : window_(window), source_(source) {
  const double res = source.resolution_m;
  if (std::abs(window.resolution_m - res) > 1e-9 * res ||
      std::abs(window.origin.yaw - source.origin.yaw) > 1e-9) {
    return;
  }
  const core::Vec2 g = source.world_to_grid(window.origin.position());
  const double rx = std::round(g.x);
  const double ry = std::round(g.y);
  if (std::abs(g.x - rx) < 1e-6 && std::abs(g.y - ry) < 1e-6 && std::abs(rx) < 1e8 &&
      std::abs(ry) < 1e8) {
    aligned_ = true;
    dx_ = static_cast<int>(rx);
    dy_ = static_cast<int>(ry);
  }
}

}  // namespace amr::costmap
