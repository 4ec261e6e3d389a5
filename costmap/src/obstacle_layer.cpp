#include "amr/costmap/obstacle_layer.hpp"

#include <cmath>
#include <cstdlib>

namespace amr::costmap {

core::Status ObstacleLayer::set_scan(const LaserScan& scan) {
  if (auto s = check_pose(scan.sensor_pose, "obstacle scan"); !s) {
    return s;
  }
  if (scan.ranges_m.size() != scan.angles_rad.size()) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            "obstacle scan: expected as many angles as ranges, got " +
                                std::to_string(scan.angles_rad.size()) + " angles for " +
                                std::to_string(scan.ranges_m.size()) + " ranges");
  }
  LaserScan& slot = input_.back();
  slot.sensor_pose = scan.sensor_pose;
  slot.ranges_m.assign(scan.ranges_m.begin(), scan.ranges_m.end());
  slot.angles_rad.assign(scan.angles_rad.begin(), scan.angles_rad.end());
  slot.range_max_m = scan.range_max_m;
  slot.stamp = scan.stamp;
  input_.publish();
  notify();
  return {};
}

void ObstacleLayer::update_bounds(const UpdateContext& ctx, CellWindow& bounds) {
  if (clear_requested_.exchange(false, std::memory_order_acq_rel)) {
    const CellWindow all{0, 0, grid_.width(), grid_.height()};
    grid_.fill(all, 0);
    mark_dirty(all);
  }
  if (input_.fetch()) {
    apply_scan(ctx, input_.front());
    note_input(input_.front().stamp);
  }
  report_dirty(bounds);
}

void ObstacleLayer::update_costs(const UpdateContext& /*ctx*/, const CellWindow& /*window*/) {
  // Marking and clearing happen when the scan is taken (update_bounds); the grid is current.
  (void)take_dirty();
}

void ObstacleLayer::apply_scan(const UpdateContext& ctx, const LaserScan& scan) {
  const core::GridGeometry& g = ctx.window;
  const core::Vec2 origin = g.world_to_grid(scan.sensor_pose.position());
  const int ox = static_cast<int>(std::floor(origin.x));
  const int oy = static_cast<int>(std::floor(origin.y));
  for (std::size_t i = 0; i < scan.ranges_m.size(); ++i) {
    const double r = scan.ranges_m[i];
    const double a = scan.angles_rad[i];
    if (!std::isfinite(a)) {
      continue;
    }
    // No return (NaN, inf, <= 0 or at the sensor's limit): clear along the whole beam.
    const bool hit = std::isfinite(r) && r > 0.0 && r < scan.range_max_m;
    const double beam = hit ? r : static_cast<double>(scan.range_max_m);
    const double clear_len = std::min(beam, raytrace_max_range_m_);
    const double yaw = scan.sensor_pose.yaw + a;
    const core::Vec2 dir{std::cos(yaw), std::sin(yaw)};
    const core::Vec2 end_w{scan.sensor_pose.x + dir.x * clear_len,
                           scan.sensor_pose.y + dir.y * clear_len};
    const core::Vec2 end = g.world_to_grid(end_w);
    const bool mark = hit && r <= max_obstacle_range_m_ && r <= raytrace_max_range_m_;
    trace(ox, oy, static_cast<int>(std::floor(end.x)), static_cast<int>(std::floor(end.y)), mark);
    if (hit && r <= max_obstacle_range_m_ && !mark) {
      // A hit beyond the clearing range but inside the marking range is still marked.
      const core::Vec2 hit_g =
          g.world_to_grid({scan.sensor_pose.x + dir.x * r, scan.sensor_pose.y + dir.y * r});
      const int hx = static_cast<int>(std::floor(hit_g.x));
      const int hy = static_cast<int>(std::floor(hit_g.y));
      if (hx >= 0 && hy >= 0 && hx < grid_.width() && hy < grid_.height()) {
        grid_.at(hx, hy) = core::kLethalCost;
        mark_dirty({hx, hy, hx + 1, hy + 1});
      }
    }
  }
}

void ObstacleLayer::trace(int x0, int y0, int x1, int y1, bool mark_end) {
  // Bresenham from the sensor cell to the end cell; cells outside the window are skipped.
  const int w = grid_.width();
  const int h = grid_.height();
  const int dx = std::abs(x1 - x0);
  const int dy = -std::abs(y1 - y0);
  const int sx = x0 < x1 ? 1 : -1;
  const int sy = y0 < y1 ? 1 : -1;
  int err = dx + dy;
  int x = x0;
  int y = y0;
  CellWindow touched{};
  while (true) {
    const bool last = x == x1 && y == y1;
    if (x >= 0 && y >= 0 && x < w && y < h) {
      std::uint8_t& c = grid_.at(x, y);
      const std::uint8_t v = last && mark_end ? core::kLethalCost : core::kFreeCost;
      if (c != v) {
        c = v;
        touched = touched.united({x, y, x + 1, y + 1});
      }
    }
    if (last) {
      break;
    }
    const int e2 = 2 * err;
    if (e2 >= dy) {
      err += dy;
      x += sx;
    }
    if (e2 <= dx) {
      err += dx;
      y += sy;
    }
  }
  mark_dirty(touched);
}

}  // namespace amr::costmap
