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
  row_.assign(static_cast<std::size_t>(std::max(window.width, 0)), 0);
  lethal_.assign(window.cell_count(), 0);
  full_pending_ = true;
  strip_count_ = 0;
  departed_count_ = 0;
}

CellWindow InflationLayer::remembered_sources_in(const CellWindow& w) const noexcept {
  CellWindow box{};
  for (int y = w.y0; y < w.y1; ++y) {
    for (int x = w.x0; x < w.x1; ++x) {
      if (lethal_[grid_.index(x, y)] != 0) {
        box = box.united({x, y, x + 1, y + 1});
      }
    }
  }
  return box;
}

void InflationLayer::on_scrolled(std::span<const CellWindow> exposed) {
  const int w = grid_.width();
  const int h = grid_.height();
  const int r = radius_cells_;
  const CellWindow all = CellWindow::full(w, h);
  for (const CellWindow& raw : exposed) {
    const CellWindow e = raw.clipped(w, h);
    if (e.empty()) {
      continue;
    }
    const bool column_strip = e.y0 == 0 && e.y1 == h && e.x1 - e.x0 < w;
    const bool row_strip = e.x0 == 0 && e.x1 == w && e.y1 - e.y0 < h;
    if ((!column_strip && !row_strip) || strip_count_ >= kMaxPending ||
        departed_count_ >= kMaxPending) {
      full_pending_ = true;  // a jump (or an unexpected shape): inflate everything afresh
      continue;
    }
    // The ring reuses the storage of the cells that scrolled out for the ones that came in:
    // what is remembered there is what left. Lethal cells that left inflated a band of the
    // radius along the opposite (trailing) edge, which a fresh window would not have.
    if (!remembered_sources_in(e).empty()) {
      CellWindow band{};
      if (column_strip) {
        band = e.x1 == w ? CellWindow{0, 0, r, h} : CellWindow{w - r, 0, w, h};
      } else {
        band = e.y1 == h ? CellWindow{0, 0, w, r} : CellWindow{0, h - r, w, h};
      }
      departed_[departed_count_++] = band.intersected(all);
    }
    for (int y = e.y0; y < e.y1; ++y) {
      for (int x = e.x0; x < e.x1; ++x) {
        lethal_[grid_.index(x, y)] = 0;
      }
    }
    grid_.fill(e, 0);
    strips_[strip_count_++] = e;
  }
}

void InflationLayer::update_bounds(const UpdateContext& /*ctx*/, CellWindow& bounds) {
  const int w = grid_.width();
  const int h = grid_.height();
  below_bounds_ = bounds.clipped(w, h);
  CellWindow mine = below_bounds_.grown(radius_cells_);
  for (std::size_t i = 0; i < strip_count_; ++i) {
    mine = mine.united(strips_[i].grown(radius_cells_));
  }
  for (std::size_t i = 0; i < departed_count_; ++i) {
    mine = mine.united(departed_[i]);
  }
  if (full_pending_ || (full_recompute_ && !mine.empty())) {
    mine = CellWindow::full(w, h);
  }
  bounds = bounds.united(mine.clipped(w, h));
}

CellWindow InflationLayer::refresh_sources(const UpdateContext& ctx, const CellWindow& window) {
  const CellWindow w = window.clipped(grid_.width(), grid_.height());
  CellWindow changed{};
  if (w.empty()) {
    return changed;
  }
  const int n = w.x1 - w.x0;
  for (int y = w.y0; y < w.y1; ++y) {
    std::fill_n(row_.begin(), n, std::uint8_t{0});
    const CellWindow row{w.x0, y, w.x1, y + 1};
    for (const Layer* layer : ctx.below) {
      if (!layer->body_obstacle()) {
        continue;
      }
      layer->costs().for_each_run(row, [&](int, int x, const std::uint8_t* p, int count) {
        std::uint8_t* dst = row_.data() + (x - w.x0);
        for (int i = 0; i < count; ++i) {
          dst[i] = std::max(dst[i], p[i]);
        }
      });
    }
    int first = -1;
    int last = -1;
    const std::uint8_t* storage = grid_.storage().data();
    grid_.for_each_run(row, [&](int, int x, std::uint8_t* p, int count) {
      // lethal_ shares grid_'s storage layout: the run's offset addresses it too.
      std::uint8_t* seen = lethal_.data() + (p - storage);
      const std::uint8_t* cost = row_.data() + (x - w.x0);
      for (int i = 0; i < count; ++i) {
        const std::uint8_t lethal = cost[i] == core::kLethalCost ? 1 : 0;
        if (seen[i] != lethal) {
          seen[i] = lethal;
          last = x + i - w.x0;
          if (first < 0) {
            first = last;
          }
        }
      }
    });
    if (first >= 0) {
      changed = changed.united({w.x0 + first, y, w.x0 + last + 1, y + 1});
    }
  }
  return changed;
}

void InflationLayer::update_costs(const UpdateContext& ctx, const CellWindow& /*window*/) {
  last_inflated_cells_ = 0;
  const int w = grid_.width();
  const int h = grid_.height();
  const CellWindow all = CellWindow::full(w, h);
  const bool anything = strip_count_ > 0 || departed_count_ > 0 || !below_bounds_.empty();
  if (full_pending_ || (full_recompute_ && anything)) {
    (void)refresh_sources(ctx, all);
    inflate(ctx, all);
  } else {
    // At most two trailing bands and one box of changed sources.
    std::array<CellWindow, kMaxPending + 1> boxes{};
    std::size_t count = 0;
    // Strips that came in: their own cells exactly; the overlap only gains sources from them,
    // so their kernels are stamped on with max (exact: a cell's cost is the max over its
    // sources). Cells that also lost sources lie in a trailing band, recomputed after this.
    for (std::size_t i = 0; i < strip_count_; ++i) {
      const CellWindow arrived = refresh_sources(ctx, strips_[i]);
      inflate(ctx, strips_[i]);
      if (!arrived.empty()) {
        stamp_sources_in(arrived);
      }
    }
    for (std::size_t i = 0; i < departed_count_; ++i) {
      boxes[count++] = departed_[i];
    }
    if (const CellWindow changed = refresh_sources(ctx, below_bounds_); !changed.empty()) {
      boxes[count++] = changed.grown(radius_cells_).intersected(all);
    }
    for (std::size_t i = 0; i < count; ++i) {
      inflate(ctx, boxes[i]);
    }
  }
  full_pending_ = false;
  strip_count_ = 0;
  departed_count_ = 0;
  below_bounds_ = {};
}

void InflationLayer::stamp_sources_in(const CellWindow& w) {
  const int width = grid_.width();
  const int height = grid_.height();
  for (int y = w.y0; y < w.y1; ++y) {
    for (int x = w.x0; x < w.x1; ++x) {
      if (lethal_[grid_.index(x, y)] == 0) {
        continue;
      }
      for (const KernelRow& k : kernel_) {
        const int ty = y + k.dy;
        const int first = x + k.dx0;
        const int tx0 = std::max(0, first);
        const int tx1 = std::min(width, first + static_cast<int>(k.costs.size()));
        if (ty < 0 || ty >= height || tx0 >= tx1) {
          continue;
        }
        last_inflated_cells_ += static_cast<std::size_t>(tx1 - tx0);
        grid_.for_each_run({tx0, ty, tx1, ty + 1}, [&](int, int rx, std::uint8_t* p, int n) {
          const std::uint8_t* src = k.costs.data() + (rx - first);
          for (int i = 0; i < n; ++i) {
            p[i] = std::max(p[i], src[i]);
          }
        });
      }
    }
  }
}

void InflationLayer::inflate(const UpdateContext& ctx, const CellWindow& window) {
  const CellWindow d = window.clipped(grid_.width(), grid_.height());
  if (d.empty()) {
    return;
  }
  last_inflated_cells_ += d.cell_count();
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
    if (!layer->body_obstacle()) {
      continue;
    }
    layer->costs().for_each_run(s, [&](int y, int x, const std::uint8_t* p, int n) {
      std::uint8_t* dst = sources_.data() + at(x - s.x0, y - s.y0);
      for (int i = 0; i < n; ++i) {
        dst[i] = std::max(dst[i], p[i]);
      }
    });
  }
  // Stamp the kernel around every lethal source (max keeps the nearest source's cost), only
  // onto d: sources in the margin around it contribute, their kernels beyond d are not needed.
  const int lx0 = d.x0 - s.x0;
  const int ly0 = d.y0 - s.y0;
  const int lx1 = d.x1 - s.x0;
  const int ly1 = d.y1 - s.y0;
  for (int y = 0; y < sh; ++y) {
    const std::uint8_t* row = sources_.data() + at(0, y);
    for (int x = 0; x < sw; ++x) {
      if (row[x] != core::kLethalCost) {
        continue;
      }
      for (const KernelRow& k : kernel_) {
        const int ty = y + k.dy;
        if (ty < ly0 || ty >= ly1) {
          continue;
        }
        const int tx0 = std::max(lx0, x + k.dx0);
        const int tx1 = std::min(lx1, x + k.dx0 + static_cast<int>(k.costs.size()));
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
