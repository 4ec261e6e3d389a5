#pragma once

// Shared by the localization tests: a non-symmetric test map built in code, a lidar that
// ray-casts it with seeded Gaussian noise, and noisy differential-drive odometry.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "amr/core/angles.hpp"
#include "amr/core/pose.hpp"
#include "amr/localization/laser_scan.hpp"
#include "amr/localization/map_convention.hpp"
#include "amr/localization/ray_caster.hpp"

namespace amr::localization::testing {

/// 20 m x 12 m at 5 cm, origin (-1, -0.5): outer walls, an inner block, pillars, an L, a
/// slanted wall and a notch, placed so that no rotation or mirror maps the room onto itself.
inline OccupancyGrid make_test_map() {
  const core::GridGeometry g{400, 240, 0.05, {-1.0, -0.5, 0.0}};
  OccupancyGrid map(g, core::kFreeCost);
  // Cells whose centre lies in [x0, x1] x [y0, y1] (the origin is axis-aligned).
  const auto for_cells = [&](double x0, double y0, double x1, double y1, auto&& fn) {
    const int cx0 = std::max(0, static_cast<int>(std::floor((x0 - g.origin.x) / g.resolution_m)));
    const int cy0 = std::max(0, static_cast<int>(std::floor((y0 - g.origin.y) / g.resolution_m)));
    const int cx1 =
        std::min(g.width - 1, static_cast<int>(std::floor((x1 - g.origin.x) / g.resolution_m)));
    const int cy1 =
        std::min(g.height - 1, static_cast<int>(std::floor((y1 - g.origin.y) / g.resolution_m)));
    for (int cy = cy0; cy <= cy1; ++cy) {
      for (int cx = cx0; cx <= cx1; ++cx) {
        const core::Vec2 c = g.cell_center({cx, cy});
        if (c.x >= x0 && c.x <= x1 && c.y >= y0 && c.y <= y1) {
          fn(core::Cell{cx, cy}, c);
        }
      }
    }
  };
  const auto fill_rect = [&](double x0, double y0, double x1, double y1, std::uint8_t v) {
    for_cells(x0, y0, x1, y1, [&](core::Cell cell, core::Vec2) { map.at(cell) = v; });
  };
  const auto fill_disc = [&](double x, double y, double r) {
    for_cells(x - r, y - r, x + r, y + r, [&](core::Cell cell, core::Vec2 c) {
      if (std::hypot(c.x - x, c.y - y) <= r) {
        map.at(cell) = core::kLethalCost;
      }
    });
  };
  const double x_min = -1.0;
  const double y_min = -0.5;
  const double x_max = 19.0;
  const double y_max = 11.5;
  fill_rect(x_min, y_min, x_max, y_min + 0.15, core::kLethalCost);  // walls
  fill_rect(x_min, y_max - 0.15, x_max, y_max, core::kLethalCost);
  fill_rect(x_min, y_min, x_min + 0.15, y_max, core::kLethalCost);
  fill_rect(x_max - 0.15, y_min, x_max, y_max, core::kLethalCost);
  fill_rect(4.0, 5.0, 10.5, 6.8, core::kLethalCost);   // inner block, off centre
  fill_rect(5.5, 10.6, 7.6, 11.5, core::kLethalCost);  // box on the top wall
  fill_rect(15.5, 8.5, 17.5, 8.8, core::kLethalCost);  // an L
  fill_rect(17.2, 6.5, 17.5, 8.8, core::kLethalCost);
  fill_rect(-1.0, 5.5, 0.4, 7.5, core::kLethalCost);  // notch on the left wall
  fill_disc(15.8, 2.8, 0.3);                          // pillars
  fill_disc(8.5, 1.2, 0.2);
  fill_disc(1.0, 10.0, 0.25);
  for (double t = 0.0; t <= 1.0; t += 0.005) {  // slanted wall bottom right
    const double x = 14.5 + 3.0 * t;
    const double y = 0.2 + 1.5 * t;
    fill_disc(x, y, 0.1);
  }
  fill_rect(11.8, 9.5, 13.8, 11.5, core::kUnknownCost);  // unexplored corner behind a wall
  fill_rect(11.6, 9.3, 14.0, 9.45, core::kLethalCost);
  return map;
}

/// A 360 degree lidar, 180 beams, mounted 0.2 m ahead of the base, turned by 0.05 rad.
inline LaserScan make_scan_template() {
  LaserScan s;
  s.angle_min = -core::kPi;
  s.angle_increment = core::kTwoPi / 180.0;
  s.range_min = 0.1;
  s.range_max = 12.0;
  s.sensor_pose = {0.2, 0.0, 0.05};
  return s;
}

class Lidar {
 public:
  Lidar(const OccupancyGrid& world, std::uint64_t seed, double sigma_m = 0.01)
      : world_(&world), rng_(seed), noise_(0.0, sigma_m) {}

  /// Ranges ray-cast from the true pose, with Gaussian noise; no-return beams stay +inf.
  void measure(const core::Pose2& truth, LaserScan& scan) {
    cast_scan(*world_, truth, 180, scan);
    for (double& r : scan.ranges) {
      if (std::isfinite(r)) {
        r = std::max(0.0, r + noise_(rng_));
      }
    }
  }

 private:
  const OccupancyGrid* world_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_;
};

/// Integrates the true motion into an odometry pose (its own frame) with wheel-like errors:
/// a scale error on distance and rotation plus white noise.
class Odometry {
 public:
  Odometry(core::Pose2 start_in_odom, std::uint64_t seed)
      : pose_(start_in_odom), rng_(seed), unit_(0.0, 1.0) {}

  void step(const core::Pose2& truth_before, const core::Pose2& truth_after) {
    const core::Pose2 d = core::relative(truth_before, truth_after);
    const double trans = std::hypot(d.x, d.y);
    const double rot = d.yaw;
    const core::Pose2 noisy{
        d.x * 1.01 + 0.01 * trans * unit_(rng_), d.y + 0.01 * trans * unit_(rng_),
        rot * 1.01 + 0.01 * std::abs(rot) * unit_(rng_) + 0.002 * trans * unit_(rng_)};
    pose_ = core::compose(pose_, noisy);
  }
  const core::Pose2& pose() const { return pose_; }
  void reset(core::Pose2 p) { pose_ = p; }

 private:
  core::Pose2 pose_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_;
};

/// The test route: a 32 m loop around the inner block, driven at 0.5 m/s, poses every 0.1 s.
inline std::vector<core::Pose2> make_route() {
  std::vector<core::Pose2> poses;
  core::Pose2 p{2.0, 3.0, 0.0};
  poses.push_back(p);
  const double dt = 0.1;
  const double v = 0.5;
  const auto drive = [&](double length_m, double turn_rad) {
    const int steps = static_cast<int>(std::lround(length_m / (v * dt)));
    for (int i = 0; i < steps; ++i) {
      p = core::compose(p, core::Pose2{v * dt, 0.0, 0.0});
      if (turn_rad != 0.0) {
        p.yaw = core::normalize_angle(p.yaw + turn_rad / steps);
      }
      poses.push_back(p);
    }
  };
  const double arc = core::kPi / 2.0;  // quarter circles of radius 1 m: length pi/2
  drive(10.0, 0.0);
  drive(arc, arc);
  drive(4.0, 0.0);
  drive(arc, arc);
  drive(10.0, 0.0);
  drive(arc, arc);
  drive(4.0, 0.0);
  drive(arc, arc);
  return poses;
}

inline double route_length(const std::vector<core::Pose2>& route) {
  double length = 0.0;
  for (std::size_t i = 1; i < route.size(); ++i) {
    length += core::distance(route[i - 1].position(), route[i].position());
  }
  return length;
}

}  // namespace amr::localization::testing
