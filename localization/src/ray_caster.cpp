#include "amr/localization/ray_caster.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace amr::localization {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Clips the ray p + t d (cell units) to the box [0, w] x [0, h]; returns the entry parameter,
/// or a negative value when the ray misses the box before `t_max`.
double entry_parameter(double px, double py, double dx, double dy, double w, double h,
                       double t_max) noexcept {
  double t0 = 0.0;
  double t1 = t_max;
  const auto slab = [&](double p, double d, double hi) {
    if (d == 0.0) {
      return p >= 0.0 && p < hi;
    }
    double ta = (0.0 - p) / d;
    double tb = (hi - p) / d;
    if (ta > tb) {
      std::swap(ta, tb);
    }
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    return t0 <= t1;
  };
  if (!slab(px, dx, w) || !slab(py, dy, h)) {
    return -1.0;
  }
  return t0;
}

}  // namespace

double cast_ray(const OccupancyGrid& grid, core::Vec2 origin, double angle_rad, double max_range_m,
                const RayCastOptions& options) noexcept {
  const core::GridGeometry& g = grid.geometry();
  if (g.width <= 0 || g.height <= 0 || !(max_range_m > 0.0) || !std::isfinite(angle_rad) ||
      !std::isfinite(origin.x) || !std::isfinite(origin.y)) {
    return kInf;
  }
  const double inv_res = 1.0 / g.resolution_m;
  const core::Vec2 p = g.world_to_grid(origin);
  const double a = angle_rad - g.origin.yaw;
  const double dx = std::cos(a);
  const double dy = std::sin(a);
  const double t_max = max_range_m * inv_res;  // [cells]
  const auto w = static_cast<double>(g.width);
  const auto h = static_cast<double>(g.height);

  double px = p.x;
  double py = p.y;
  double t = 0.0;
  if (!(px >= 0.0 && py >= 0.0 && px < w && py < h)) {
    const double t_in = entry_parameter(px, py, dx, dy, w, h, t_max);
    if (t_in < 0.0) {
      return kInf;
    }
    t = t_in;
    px += t_in * dx;
    py += t_in * dy;
  }
  int ix = std::clamp(static_cast<int>(std::floor(px)), 0, g.width - 1);
  int iy = std::clamp(static_cast<int>(std::floor(py)), 0, g.height - 1);
  const int step_x = dx > 0.0 ? 1 : -1;
  const int step_y = dy > 0.0 ? 1 : -1;
  const double delta_x = dx != 0.0 ? std::abs(1.0 / dx) : kInf;
  const double delta_y = dy != 0.0 ? std::abs(1.0 / dy) : kInf;
  // Ray parameter at which the next vertical / horizontal cell border is crossed.
  double next_x = dx > 0.0   ? t + (ix + 1 - px) * delta_x
                  : dx < 0.0 ? t + (px - ix) * delta_x
                             : kInf;
  double next_y = dy > 0.0   ? t + (iy + 1 - py) * delta_y
                  : dy < 0.0 ? t + (py - iy) * delta_y
                             : kInf;

  const std::uint8_t* cells = grid.data();
  const auto stride = static_cast<std::ptrdiff_t>(g.width);
  const auto blocks = [&](int cx, int cy) {
    const std::uint8_t c = cells[cy * stride + cx];
    return is_occupied(c) || (options.unknown_blocks && is_unknown(c));
  };
  while (true) {
    if (blocks(ix, iy)) {
      return t * g.resolution_m;
    }
    if (next_x < next_y) {
      t = next_x;
      next_x += delta_x;
      ix += step_x;
    } else {
      t = next_y;
      next_y += delta_y;
      iy += step_y;
    }
    if (t > t_max) {
      return kInf;
    }
    if (ix < 0 || iy < 0 || ix >= g.width || iy >= g.height) {
      // A grid is convex: a ray that leaves it never comes back.
      return options.outside_blocks ? t * g.resolution_m : kInf;
    }
  }
}

void cast_scan(const OccupancyGrid& grid, const core::Pose2& sensor_pose,
               std::span<const double> angles, double max_range_m, std::span<double> ranges_out,
               const RayCastOptions& options) noexcept {
  const std::size_t n = std::min(angles.size(), ranges_out.size());
  for (std::size_t i = 0; i < n; ++i) {
    ranges_out[i] =
        cast_ray(grid, sensor_pose.position(), sensor_pose.yaw + angles[i], max_range_m, options);
  }
}

std::vector<double> cast_scan(const OccupancyGrid& grid, const core::Pose2& sensor_pose,
                              std::span<const double> angles, double max_range_m,
                              const RayCastOptions& options) {
  std::vector<double> ranges(angles.size());
  cast_scan(grid, sensor_pose, angles, max_range_m, ranges, options);
  return ranges;
}

void cast_scan(const OccupancyGrid& grid, const core::Pose2& robot_pose, std::size_t beam_count,
               LaserScan& scan, const RayCastOptions& options) {
  scan.ranges.resize(beam_count);
  const core::Pose2 sensor = core::compose(robot_pose, scan.sensor_pose);
  for (std::size_t i = 0; i < beam_count; ++i) {
    scan.ranges[i] =
        cast_ray(grid, sensor.position(), sensor.yaw + scan.bearing(i), scan.range_max, options);
  }
}

}  // namespace amr::localization
