#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace amr::costmap {

/// A half-open rectangle of window cells [x0, x1) x [y0, y1); empty when x0 >= x1 or y0 >= y1.
struct CellWindow {
  int x0 = 0;
  int y0 = 0;
  int x1 = 0;
  int y1 = 0;

  static constexpr CellWindow full(int width, int height) noexcept { return {0, 0, width, height}; }
  constexpr bool empty() const noexcept { return x0 >= x1 || y0 >= y1; }
  constexpr std::size_t cell_count() const noexcept {
    return empty() ? 0U : static_cast<std::size_t>(x1 - x0) * static_cast<std::size_t>(y1 - y0);
  }
  /// Smallest window holding both (an empty side is ignored).
  constexpr CellWindow united(const CellWindow& o) const noexcept {
    if (o.empty()) {
      return *this;
    }
    if (empty()) {
      return o;
    }
    return {std::min(x0, o.x0), std::min(y0, o.y0), std::max(x1, o.x1), std::max(y1, o.y1)};
  }
  constexpr CellWindow intersected(const CellWindow& o) const noexcept {
    return {std::max(x0, o.x0), std::max(y0, o.y0), std::min(x1, o.x1), std::min(y1, o.y1)};
  }
  constexpr CellWindow grown(int cells) const noexcept {
    return empty() ? *this : CellWindow{x0 - cells, y0 - cells, x1 + cells, y1 + cells};
  }
  constexpr CellWindow clipped(int width, int height) const noexcept {
    return intersected(full(width, height));
  }
  friend constexpr bool operator==(const CellWindow&, const CellWindow&) noexcept = default;
};

/// One layer's costs over the master window, addressed as a ring (torus): when the rolling
/// window moves by whole cells only the ring offset changes, so the overlap is never copied;
/// the cells that scrolled in are reset and recomputed by their layer. For a global costmap
/// the offset stays 0 and this is a plain row-major grid.
class LayerGrid {
 public:
  /// Start-up only (allocates).
  void reset(int width, int height, std::uint8_t fill) {
    width_ = width;
    height_ = height;
    offset_x_ = 0;
    offset_y_ = 0;
    cells_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), fill);
  }
  int width() const noexcept { return width_; }
  int height() const noexcept { return height_; }

  /// The window moved by (dx, dy) cells: window cell (x, y) now holds what (x + dx, y + dy)
  /// held. No copy, no allocation.
  void scroll(int dx, int dy) noexcept {
    offset_x_ = wrap(offset_x_ + dx, width_);
    offset_y_ = wrap(offset_y_ + dy, height_);
  }

  /// Storage index of window cell (x, y); precondition 0 <= x < width, 0 <= y < height.
  std::size_t index(int x, int y) const noexcept {
    int sx = x + offset_x_;
    if (sx >= width_) {
      sx -= width_;
    }
    int sy = y + offset_y_;
    if (sy >= height_) {
      sy -= height_;
    }
    return static_cast<std::size_t>(sy) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(sx);
  }
  std::uint8_t& at(int x, int y) noexcept { return cells_[index(x, y)]; }
  std::uint8_t at(int x, int y) const noexcept { return cells_[index(x, y)]; }

  /// Calls f(y, x, cells, count) for the contiguous storage runs covering `w` (clipped), row
  /// by row: at most two runs per row (split where the ring wraps).
  template <class F>
  void for_each_run(const CellWindow& w, F&& f) {
    for_each_run_impl(*this, w, f);
  }
  template <class F>
  void for_each_run(const CellWindow& w, F&& f) const {
    for_each_run_impl(*this, w, f);
  }

  void fill(const CellWindow& w, std::uint8_t value) noexcept {
    for_each_run(w, [value](int, int, std::uint8_t* p, int n) { std::fill(p, p + n, value); });
  }

  const std::vector<std::uint8_t>& storage() const noexcept { return cells_; }

 private:
  static int wrap(int v, int n) noexcept {
    if (n <= 0) {
      return 0;
    }
    v %= n;
    return v < 0 ? v + n : v;
  }

  template <class Self, class F>
  static void for_each_run_impl(Self& self, const CellWindow& window, F& f) {
    const CellWindow w = window.clipped(self.width_, self.height_);
    if (w.empty()) {
      return;
    }
    auto* base = self.cells_.data();
    for (int y = w.y0; y < w.y1; ++y) {
      int x = w.x0;
      while (x < w.x1) {
        const std::size_t i = self.index(x, y);
        const int storage_x = static_cast<int>(i % static_cast<std::size_t>(self.width_));
        const int run = std::min(w.x1 - x, self.width_ - storage_x);
        f(y, x, base + i, run);
        x += run;
      }
    }
  }

  int width_ = 0;
  int height_ = 0;
  int offset_x_ = 0;
  int offset_y_ = 0;
  std::vector<std::uint8_t> cells_;
};

}  // namespace amr::costmap
