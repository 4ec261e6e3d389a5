#include "amr/costmap/lane_layer.hpp"

#include <cmath>
#include <limits>

#include "amr/core/angles.hpp"
#include "amr/costmap/window_sampler.hpp"

namespace amr::costmap {

core::Status LaneLayer::set_lanes(core::Grid<std::uint16_t> lanes, core::Nanoseconds stamp) {
  if (auto s = lanes.geometry().validate(); !s) {
    return core::make_error(s.error().code, "lane mask: " + s.error().message);
  }
  if (reference_ && !lanes.geometry().same_as(*reference_)) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            "lane mask: expected the map's geometry (" +
                                describe_geometry(*reference_) + "), got " +
                                describe_geometry(lanes.geometry()));
  }
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    const std::uint16_t v = lanes[i];
    if (v > core::kMaxLanePixel && v != core::kNoLane) {
      const core::Cell c = lanes.geometry().cell_of_index(i);
      return core::make_error(core::ErrorCode::invalid_argument,
                              "lane mask: cell (" + std::to_string(c.x) + ", " +
                                  std::to_string(c.y) + ") = " + std::to_string(v) +
                                  ", expected 0..35999 (0.01 deg) or 65535 (no lane)");
    }
  }
  Input& slot = input_.back();
  slot.lanes = std::move(lanes);
  slot.stamp = stamp;
  slot.valid = true;
  input_.publish();
  notify();
  return {};
}

void LaneLayer::build_table(double yaw_rad) noexcept {
  // Every 16-bit value: valid directions through Algorithm 1, the rest (65535 = no lane)
  // through the same function, which gives them 0.
  for (std::size_t p = 0; p < table_.size(); ++p) {
    table_[p] = core::lane_pixel_cost(yaw_rad, static_cast<std::uint16_t>(p), rule_);
  }
}

void LaneLayer::update_bounds(const UpdateContext& ctx, CellWindow& bounds) {
  if (input_.fetch()) {
    mark_dirty(CellWindow::full(grid_.width(), grid_.height()));
    note_input(input_.front().stamp);
  }
  if (ctx.has_robot) {
    const double yaw = ctx.robot.pose.yaw;
    if (std::isnan(computed_yaw_) ||
        std::abs(core::normalize_angle(yaw - computed_yaw_)) > yaw_step_rad_) {
      computed_yaw_ = yaw;
      build_table(yaw);
      mark_dirty(CellWindow::full(grid_.width(), grid_.height()));
    }
  }
  report_dirty(bounds);
}

void LaneLayer::update_costs(const UpdateContext& ctx, const CellWindow& /*window*/) {
  const CellWindow d = take_dirty();
  if (d.empty()) {
    return;
  }
  const Input& in = input_.front();
  if (!in.valid || std::isnan(computed_yaw_)) {
    grid_.fill(d, 0);  // no mask or no yaw yet: lanes cost nothing
    return;
  }
  const std::uint16_t* lanes = in.lanes.data();
  const std::uint8_t* table = table_.data();
  WindowSampler(ctx.window, in.lanes.geometry())
      .fill_runs(
          grid_, d,
          [&](std::uint8_t* dst, std::size_t i, int n) {
            const std::uint16_t* src = lanes + i;
            for (int k = 0; k < n; ++k) {
              dst[k] = table[src[k]];
            }
          },
          [](std::uint8_t* dst, int n) { std::fill(dst, dst + n, std::uint8_t{0}); });
}

}  // namespace amr::costmap
