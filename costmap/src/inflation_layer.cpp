#include "amr/costmap/inflation_layer.hpp"

#include <algorithm>
#include <cmath>

namespace amr::costmap {

InflationLayer::InflationLayer(double inflation_radius_m, double cost_scaling_factor,
                               double inscribed_radius_m)
    : Layer("inflation"),
      inflation_radius_m_(inflation_radius_m),
      cost_scaling_factor_(cost_scaling_factor),
      inscribed_radius_m_(inscribed_radius_m) {}

std::uint8_t InflationLayer::cost_at(double distance_m) const noexcept {
  if (distance_m <= 0.0) {
    return core::kLethalCost;
  }
  if (distance_m <= inscribed_radius_m_) {
    return core::kInscribedCost;
  }
  const double factor = std::exp(-cost_scaling_factor_ * (distance_m - inscribed_radius_m_));
  return static_cast<std::uint8_t>(static_cast<double>(core::kInscribedCost - 1) * factor);
}

void InflationLayer::build_kernel(double resolution_m) {
  kernel_resolution_m_ = resolution_m;
  // Nav2: cell_inflation_radius = ceil(inflation_radius / resolution); cells farther than
  // that (in cells, between centres) are not inflated.
  radius_cells_ = static_cast<int>(std::ceil(inflation_radius_m_ / resolution_m - 1e-9));
  kernel_.clear();
  const int r = radius_cells_;
  for (int dy = -r; dy <= r; ++dy) {
    const int span =
        static_cast<int>(std::floor(std::sqrt(static_cast<double>(r * r - dy * dy)) + 1e-9));
    KernelRow row;
    row.dy = dy;
    row.dx0 = -span;
    for (int dx = -span; dx <= span; ++dx) {
      const double d = std::hypot(static_cast<double>(dx), static_cast<double>(dy));
      row.costs.push_back(cost_at(d * resolution_m));
    }
    kernel_.push_back(std::move(row));
  }
}

void InflationLayer::resize(const core::GridGeometry& window) {
  Layer::resize(window);
  build_kernel(window.resolution_m);
  sources_.assign(window.cell_count(), 0);
  out_.assign(window.cell_count(), 0);
}

void InflationLayer::on_scrolled(std::span<const CellWindow> exposed) {
  // Lethal cells scrolling in change the inflation up to a radius inside the old area; cells
  // near the trailing edges lose the sources that scrolled out (the window inflates only what
  // it holds, like a freshly built one).
  for (const CellWindow& w : exposed) {
    grid_.fill(w, 0);
    mark_dirty(w.grown(radius_cells_));
  }
  if (!exposed.empty()) {
    const int w = grid_.width();
    const int h = grid_.height();
    const int r = radius_cells_;
    mark_dirty({0, 0, r, h});
    mark_dirty({w - r, 0, w, h});
    mark_dirty({0, 0, w, r});
    mark_dirty({0, h - r, w, h});
  }
}

void InflationLayer::update_bounds(const UpdateContext& /*ctx*/, CellWindow& bounds) {
  mark_dirty(bounds.grown(radius_cells_));
  report_dirty(bounds);
}

void InflationLayer::update_costs(const UpdateContext& ctx, const CellWindow& /*window*/) {
  const CellWindow d = take_dirty();
  if (d.empty()) {
    return;
  }
  const int r = radius_cells_;
  // Sources that can reach d lie in d grown by r.
  const CellWindow s = d.grown(r).clipped(grid_.width(), grid_.height());
  const int sw = s.x1 - s.x0;
  const int sh = s.y1 - s.y0;
  const auto at = [sw](int x, int y) {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(sw) + static_cast<std::size_t>(x);
  };
  std::fill(sources_.begin(), sources_.begin() + static_cast<std::ptrdiff_t>(s.cell_count()), 0);
  std::fill(out_.begin(), out_.begin() + static_cast<std::ptrdiff_t>(s.cell_count()), 0);
  for (const Layer* layer : ctx.below) {
    layer->costs().for_each_run(s, [&](int y, int x, const std::uint8_t* p, int n) {
      std::uint8_t* dst = sources_.data() + at(x - s.x0, y - s.y0);
      for (int i = 0; i < n; ++i) {
        dst[i] = std::max(dst[i], p[i]);
      }
    });
  }
  // Stamp the kernel around every lethal source (max keeps the nearest source's cost).
  for (int y = 0; y < sh; ++y) {
    const std::uint8_t* row = sources_.data() + at(0, y);
    for (int x = 0; x < sw; ++x) {
      if (row[x] != core::kLethalCost) {
        continue;
      }
      for (const KernelRow& k : kernel_) {
        const int ty = y + k.dy;
        if (ty < 0 || ty >= sh) {
          continue;
        }
        const int tx0 = std::max(0, x + k.dx0);
        const int tx1 = std::min(sw, x + k.dx0 + static_cast<int>(k.costs.size()));
        if (tx0 >= tx1) {
          continue;
        }
        std::uint8_t* dst = out_.data() + at(tx0, ty);
        const std::uint8_t* src = k.costs.data() + (tx0 - (x + k.dx0));
        const int n = tx1 - tx0;
        for (int i = 0; i < n; ++i) {
          dst[i] = std::max(dst[i], src[i]);
        }
      }
    }
  }
  grid_.for_each_run(d, [&](int y, int x, std::uint8_t* p, int n) {
    std::copy_n(out_.data() + at(x - s.x0, y - s.y0), n, p);
  });
}

}  // namespace amr::costmap
