#include "amr/costmap/prohibition_layer.hpp"

#include "amr/costmap/window_sampler.hpp"

namespace amr::costmap {

core::Status ProhibitionLayer::set_mask(core::Grid<std::uint8_t> mask, core::Nanoseconds stamp) {
  if (auto s = mask.geometry().validate(); !s) {
    return core::make_error(s.error().code, "prohibition mask: " + s.error().message);
  }
  if (reference_ && !mask.geometry().same_as(*reference_)) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            "prohibition mask: expected the map's geometry (" +
                                describe_geometry(*reference_) + "), got " +
                                describe_geometry(mask.geometry()));
  }
  Input& slot = input_.back();
  slot.mask = std::move(mask);
  slot.stamp = stamp;
  slot.valid = true;
  input_.publish();
  notify();
  return {};
}

void ProhibitionLayer::resize(const core::GridGeometry& window) {
  Layer::resize(window);
  escape_.assign(window.cell_count(), 0);
  queue_.assign(window.cell_count(), 0);
  escape_box_ = {};
}

std::uint8_t ProhibitionLayer::mask_cost(std::uint8_t v) const noexcept {
  if (v == core::kUnknownCost || v == core::kFreeCost) {
    return core::kFreeCost;
  }
  return v >= core::kInscribedCost ? cost_ : std::min(v, cost_);
}

void ProhibitionLayer::update_bounds(const UpdateContext& ctx, CellWindow& bounds) {
  const bool moved = !ctx.window.same_as(last_window_);
  if (input_.fetch()) {
    mark_dirty(CellWindow::full(grid_.width(), grid_.height()));
    note_input(input_.front().stamp);
  }
  // Escape state follows the robot's cell (and the window when it scrolls).
  int rx = -1;
  int ry = -1;
  if (ctx.has_robot) {
    if (const auto c = ctx.window.world_to_cell(ctx.robot.pose.position())) {
      rx = c->x;
      ry = c->y;
    }
  }
  if (rx != robot_x_ || ry != robot_y_ || moved || !dirty_.empty()) {
    robot_x_ = rx;
    robot_y_ = ry;
    const bool inside_now = rx >= 0 && grid_.at(rx, ry) > escape_cost_;
    const bool was_escaping = !escape_box_.empty();
    if (inside_now || was_escaping || !dirty_.empty()) {
      mark_dirty(escape_box_);  // old area back to normal cost
      // The new area is found after the mask is resampled, in update_costs.
      mark_dirty(inside_now || was_escaping ? CellWindow::full(grid_.width(), grid_.height())
                                            : CellWindow{});
    }
  }
  last_window_ = ctx.window;
  report_dirty(bounds);
}

void ProhibitionLayer::find_escape_area(int x0, int y0) {
  const int w = grid_.width();
  const int h = grid_.height();
  std::fill(escape_.begin(), escape_.end(), 0);
  escape_box_ = {};
  if (x0 < 0 || grid_.at(x0, y0) == core::kFreeCost) {
    return;
  }
  std::size_t head = 0;
  std::size_t tail = 0;
  const auto push = [&](int x, int y) {
    const std::size_t i =
        static_cast<std::size_t>(y) * static_cast<std::size_t>(w) + static_cast<std::size_t>(x);
    if (escape_[i] == 0 && grid_.at(x, y) != core::kFreeCost) {
      escape_[i] = 1;
      queue_[tail++] = static_cast<int>(i);
      escape_box_ = escape_box_.united({x, y, x + 1, y + 1});
    }
  };
  push(x0, y0);
  while (head < tail) {
    const int i = queue_[head++];
    const int x = i % w;
    const int y = i / w;
    if (x > 0)
      push(x - 1, y);
    if (x + 1 < w)
      push(x + 1, y);
    if (y > 0)
      push(x, y - 1);
    if (y + 1 < h)
      push(x, y + 1);
  }
}

void ProhibitionLayer::update_costs(const UpdateContext& ctx, const CellWindow& /*window*/) {
  const CellWindow d = take_dirty();
  if (d.empty()) {
    return;
  }
  const Input& in = input_.front();
  if (!in.valid) {
    grid_.fill(d, 0);
    escape_box_ = {};
    return;
  }
  const std::uint8_t* mask = in.mask.data();
  WindowSampler(ctx.window, in.mask.geometry())
      .fill_runs(
          grid_, d,
          [&](std::uint8_t* dst, std::size_t i, int n) {
            for (int k = 0; k < n; ++k) {
              dst[k] = mask_cost(mask[i + static_cast<std::size_t>(k)]);
            }
          },
          [](std::uint8_t* dst, int n) { std::fill(dst, dst + n, std::uint8_t{0}); });
  const bool inside = robot_x_ >= 0 && grid_.at(robot_x_, robot_y_) > escape_cost_;
  if (inside) {
    find_escape_area(robot_x_, robot_y_);
    const int w = grid_.width();
    for (int y = escape_box_.y0; y < escape_box_.y1; ++y) {
      for (int x = escape_box_.x0; x < escape_box_.x1; ++x) {
        if (escape_[static_cast<std::size_t>(y * w + x)] != 0) {
          grid_.at(x, y) = std::min(grid_.at(x, y), escape_cost_);
        }
      }
    }
  } else {
    escape_box_ = {};
  }
}

}  // namespace amr::costmap
