#pragma once

// Warehouse scenes for the localization tests: a long feature-poor corridor, a symmetric rack
// hall and a crowded aisle, each with the route our robot drives and the other robots (discs
// moving back and forth) its lidar sees. Built in code so the tests need no files.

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

/// Another robot: a disc shuttling between `a` and `b` at `speed_mps` (0: parked at `a`),
/// starting `phase_m` along the way.
struct Shuttle {
  core::Vec2 a;
  core::Vec2 b;
  double speed_mps = 0.0;
  double phase_m = 0.0;
  double radius_m = 0.3;

  /// Pose at time t [s]; the heading follows the direction of travel.
  core::Pose2 at(double t) const {
    const core::Vec2 d = b - a;
    const double length = std::hypot(d.x, d.y);
    if (length <= 0.0 || speed_mps <= 0.0) {
      return {a.x, a.y, std::atan2(d.y, d.x)};
    }
    const double s = std::fmod(phase_m + speed_mps * t, 2.0 * length);
    const bool back = s > length;
    const double u = back ? (2.0 * length - s) / length : s / length;
    const double yaw = std::atan2(d.y, d.x) + (back ? core::kPi : 0.0);
    return {a.x + u * d.x, a.y + u * d.y, core::normalize_angle(yaw)};
  }
  /// Velocity [m/s] in the map frame at time t.
  core::Vec2 velocity(double t) const {
    const core::Pose2 p0 = at(t);
    const core::Pose2 p1 = at(t + 1e-3);
    return {(p1.x - p0.x) / 1e-3, (p1.y - p0.y) / 1e-3};
  }
};

struct Scene {
  const char* name = "";
  OccupancyGrid map;
  std::vector<core::Pose2> route;  ///< our robot's true pose every kStep seconds
  std::vector<Shuttle> others;
  static constexpr double kStep = 0.1;  ///< [s] between route poses (one scan each)
};

/// Cells whose centre lies in [x0, x1] x [y0, y1] get `value` (axis-aligned origin).
inline void fill_rect(OccupancyGrid& map, double x0, double y0, double x1, double y1,
                      std::uint8_t value = core::kLethalCost) {
  const core::GridGeometry& g = map.geometry();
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
        map.at({cx, cy}) = value;
      }
    }
  }
}

/// Drives `p` straight for `length_m` (turning by `turn_rad` on the way) at `v` m/s.
inline void drive_leg(std::vector<core::Pose2>& poses, double length_m, double turn_rad,
                      double v = 0.5) {
  core::Pose2 p = poses.back();
  const int steps = static_cast<int>(std::lround(length_m / (v * Scene::kStep)));
  for (int i = 0; i < steps; ++i) {
    p = core::compose(p, core::Pose2{v * Scene::kStep, 0.0, 0.0});
    p.yaw = core::normalize_angle(p.yaw + turn_rad / steps);
    poses.push_back(p);
  }
}

/// Turns on the spot by `turn_rad` at 0.5 rad/s.
inline void turn_in_place(std::vector<core::Pose2>& poses, double turn_rad) {
  core::Pose2 p = poses.back();
  const int steps = static_cast<int>(std::lround(std::abs(turn_rad) / (0.5 * Scene::kStep)));
  for (int i = 0; i < steps; ++i) {
    p.yaw = core::normalize_angle(p.yaw + turn_rad / steps);
    poses.push_back(p);
  }
}

/// A 40 m x 1.6 m corridor at 5 cm: smooth walls, a door recess (1 m x 0.3 m) every 6 m on
/// alternating sides, end walls. Along the corridor only the recesses and the far end fix x.
/// The robot drives its length, turns round and comes half-way back.
inline Scene make_corridor() {
  Scene s;
  s.name = "corridor";
  s.map = OccupancyGrid({860, 60, 0.05, {-1.0, -1.5}}, core::kUnknownCost);
  fill_rect(s.map, -1.0, -1.5, 42.0, 1.5);  // solid, then carve the free space
  fill_rect(s.map, -0.5, -0.8, 41.0, 0.8, core::kFreeCost);
  for (int k = 0; k < 7; ++k) {
    const double x = 3.0 + 6.0 * k;
    const bool left = k % 2 == 0;
    fill_rect(s.map, x, left ? 0.8 : -1.1, x + 1.0, left ? 1.1 : -0.8, core::kFreeCost);
  }
  s.route.push_back({0.5, -0.35, 0.0});
  drive_leg(s.route, 39.0, 0.0);
  turn_in_place(s.route, core::kPi);
  drive_leg(s.route, 20.0, 0.0);
  // Two robots parked in recesses and one coming the other way.
  s.others.push_back({{15.5, 1.0}, {15.5, 1.0}, 0.0, 0.0, 0.3});
  s.others.push_back({{27.5, -1.0}, {27.5, -1.0}, 0.0, 0.0, 0.3});
  s.others.push_back({{38.0, 0.42}, {2.0, 0.42}, 0.4, 0.0, 0.3});
  return s;
}

/// A 26 m x 18 m hall with 16 identical rack blocks (4 m x 1.2 m; 2.4 m aisles, 1.6-1.8 m
/// cross aisles) placed with the hall's full symmetry: a half turn and both mirrors map it onto
/// itself. Only the start pose tells the twins apart. Four other robots shuttle in aisles of
/// the half the route does not drive.
inline Scene make_rack_hall() {
  Scene s;
  s.name = "rack_hall";
  s.map = OccupancyGrid({520, 360, 0.05, {-13.0, -9.0}}, core::kFreeCost);
  fill_rect(s.map, -13.0, -9.0, 13.0, -8.85);  // outer walls
  fill_rect(s.map, -13.0, 8.85, 13.0, 9.0);
  fill_rect(s.map, -13.0, -9.0, -12.85, 9.0);
  fill_rect(s.map, 12.85, -9.0, 13.0, 9.0);
  for (const double sx : {-1.0, 1.0}) {
    for (const double cx : {2.8, 8.6}) {
      for (const double sy : {-1.0, 1.0}) {
        for (const double cy : {1.8, 5.4}) {
          const double x = sx * cx;
          const double y = sy * cy;
          fill_rect(s.map, x - 2.0, y - 0.6, x + 2.0, y + 0.6);
        }
      }
    }
  }
  // Down the centre aisle, up an aisle between the racks and back along the top aisle.
  s.route.push_back({-11.5, 0.0, 0.0});
  drive_leg(s.route, 16.6, 0.0);
  drive_leg(s.route, core::kPi / 2.0 * 0.6, core::kPi / 2.0);  // 0.6 m radius quarter turn
  drive_leg(s.route, 6.0, 0.0);
  drive_leg(s.route, core::kPi / 2.0 * 0.6, core::kPi / 2.0);
  drive_leg(s.route, 10.0, 0.0);
  drive_leg(s.route, core::kPi / 2.0 * 0.6, core::kPi / 2.0);
  drive_leg(s.route, 3.0, 0.0);
  s.others.push_back({{-5.7, -8.0}, {-5.7, -1.5}, 0.5, 0.0, 0.3});
  s.others.push_back({{5.7, -1.5}, {5.7, -8.0}, 0.5, 4.0, 0.3});
  s.others.push_back({{0.0, -8.0}, {0.0, -1.5}, 0.4, 2.0, 0.3});
  s.others.push_back({{11.5, -3.6}, {-11.5, -3.6}, 0.5, 3.0, 0.3});
  return s;
}

/// A 24 m pallet-rack aisle (3 m wide at 5 cm): rack uprights every 2.7 m with pallets flush
/// with their faces, a quarter of the bays empty, so each side is a flat face with a few
/// gaps. Our robot drives the right lane; eight robots are in view, close: two ahead and two
/// behind in its lane at its speed, one coming towards it in the other lane, three parked
/// against the far rack face (picking) - a bump a robot's width in front of the face, which a
/// fleet-blind filter explains by moving the robot sideways.
inline Scene make_crowded_aisle() {
  Scene s;
  s.name = "crowded_aisle";
  s.map = OccupancyGrid({520, 120, 0.05, {-1.0, -3.0}}, core::kFreeCost);
  fill_rect(s.map, -1.0, -3.0, 25.0, -2.6);  // rack backs / walls
  fill_rect(s.map, -1.0, 2.6, 25.0, 3.0);
  fill_rect(s.map, -1.0, -3.0, -0.6, 3.0);
  fill_rect(s.map, 24.6, -3.0, 25.0, 3.0);
  for (int k = 0; k < 9; ++k) {
    const double x = 0.5 + 2.7 * k;
    for (const double side : {-1.0, 1.0}) {
      fill_rect(s.map, x, side > 0 ? 1.5 : -1.6, x + 0.1, side > 0 ? 1.6 : -1.5);  // uprights
      // Pallets in most bays, not all: the bay depth changes along the aisle.
      if ((k * 3 + (side > 0 ? 1 : 0)) % 4 != 0) {
        fill_rect(s.map, x + 0.1, side > 0 ? 1.5 : -2.5, x + 2.7, side > 0 ? 2.5 : -1.5);
      }
    }
  }
  const double x0 = 3.8;
  s.route.push_back({x0, -0.7, 0.0});
  drive_leg(s.route, 16.0, 0.0);
  const double v = 0.5;
  for (const double offset : {1.0, 2.0, -1.0, -2.2}) {  // same lane, same speed: always in view
    s.others.push_back({{x0 + offset, -0.7}, {x0 + offset + 60.0, -0.7}, v, 0.0, 0.3});
  }
  s.others.push_back({{23.5, 0.45}, {1.0, 0.45}, 0.5, 23.5 - 14.0, 0.3});
  for (const double x : {7.0, 12.0, 17.0}) {
    s.others.push_back({{x, 1.15}, {x, 1.15}, 0.0, 0.0, 0.35});
  }
  return s;
}

/// Lidar for a scene: ray-casts the map, then the other robots' discs, with Gaussian range
/// noise; no-return beams stay +inf.
class SceneLidar {
 public:
  SceneLidar(const Scene& scene, std::uint64_t seed, double sigma_m = 0.02)
      : scene_(&scene), rng_(seed), noise_(0.0, sigma_m) {}

  void measure(const core::Pose2& truth, double t, LaserScan& scan) {
    cast_scan(scene_->map, truth, 360, scan);
    const core::Pose2 sensor = core::compose(truth, scan.sensor_pose);
    for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
      const double a = sensor.yaw + scan.bearing(i);
      const core::Vec2 dir{std::cos(a), std::sin(a)};
      double& r = scan.ranges[i];
      for (const Shuttle& o : scene_->others) {
        const core::Pose2 p = o.at(t);
        // First intersection of the ray with the disc: |s + t dir - c| = radius.
        const core::Vec2 m = sensor.position() - p.position();
        const double b = core::dot(m, dir);
        const double c = core::dot(m, m) - o.radius_m * o.radius_m;
        const double disc = b * b - c;
        if (c > 0.0 && b < 0.0 && disc >= 0.0) {
          const double hit = -b - std::sqrt(disc);
          if (hit < r && hit <= scan.range_max) {
            r = hit;
          }
        }
      }
      if (std::isfinite(r)) {
        r = std::max(0.0, r + noise_(rng_));
      }
    }
  }

 private:
  const Scene* scene_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_;
};

/// A 360 degree lidar with 360 beams (one per degree), 12 m, mounted 0.2 m ahead of the base.
inline LaserScan make_warehouse_scan_template() {
  LaserScan s;
  s.angle_min = -core::kPi;
  s.angle_increment = core::kTwoPi / 360.0;
  s.range_min = 0.1;
  s.range_max = 12.0;
  s.sensor_pose = {0.2, 0.0, 0.0};
  return s;
}

}  // namespace amr::localization::testing
