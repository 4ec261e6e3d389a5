#include "amr/localization/ray_caster.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "amr/core/angles.hpp"
#include "sim_fixture.hpp"

namespace amr::localization {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// 10 m x 10 m at 0.1 m, a wall filling column 80 (x in [8.0, 8.1)) and row 20 (y in [2, 2.1)).
OccupancyGrid walls() {
  OccupancyGrid g(core::GridGeometry{100, 100, 0.1, {0.0, 0.0, 0.0}}, core::kFreeCost);
  for (int i = 0; i < 100; ++i) {
    g.at({80, i}) = core::kLethalCost;
    g.at({i, 20}) = core::kLethalCost;
  }
  return g;
}

TEST(CastRay, StopsAtTheFaceOfTheFirstOccupiedCell) {
  const OccupancyGrid g = walls();
  EXPECT_NEAR(cast_ray(g, {5.05, 5.05}, 0.0, 20.0), 2.95, 1e-9);             // +x to x = 8.0
  EXPECT_NEAR(cast_ray(g, {5.05, 5.05}, -core::kPi / 2, 20.0), 2.95, 1e-9);  // -y to y = 2.1
  // 45 degrees from (5, 5): reaches y = 2.1 first at distance 2.9 * sqrt(2).
  EXPECT_NEAR(cast_ray(g, {5.0, 5.0}, -core::kPi / 4, 20.0), 2.9 * std::sqrt(2.0), 1e-9);
}

TEST(CastRay, NoReturnIsInfinityBeyondMaxRangeOrOffTheGrid) {
  const OccupancyGrid g = walls();
  EXPECT_EQ(cast_ray(g, {5.05, 5.05}, 0.0, 2.9), kInf);             // wall at 2.95
  EXPECT_EQ(cast_ray(g, {5.05, 5.05}, core::kPi / 2, 50.0), kInf);  // leaves the grid at y = 10
  RayCastOptions border;
  border.outside_blocks = true;
  EXPECT_NEAR(cast_ray(g, {5.05, 5.05}, core::kPi / 2, 50.0, border), 4.95, 1e-9);
}

TEST(CastRay, InsideAnObstacleIsZeroAndUnknownIsOptional) {
  OccupancyGrid g = walls();
  EXPECT_EQ(cast_ray(g, {8.05, 5.0}, 0.0, 5.0), 0.0);
  g.at({60, 50}) = core::kUnknownCost;
  EXPECT_NEAR(cast_ray(g, {5.05, 5.05}, 0.0, 20.0), 2.95, 1e-9);  // passes unknown
  RayCastOptions unknown;
  unknown.unknown_blocks = true;
  EXPECT_NEAR(cast_ray(g, {5.05, 5.05}, 0.0, 20.0, unknown), 0.95, 1e-9);
  g.at({70, 50}) = core::kInscribedCost;  // 253 counts as an obstacle
  EXPECT_NEAR(cast_ray(g, {5.05, 5.05}, 0.0, 20.0), 1.95, 1e-9);
}

TEST(CastRay, OriginsOutsideTheGridAreClippedToWhereTheRayEnters) {
  const OccupancyGrid g = walls();
  EXPECT_NEAR(cast_ray(g, {-2.0, 5.05}, 0.0, 20.0), 10.0, 1e-9);  // enters at x = 0
  EXPECT_EQ(cast_ray(g, {-2.0, 5.05}, core::kPi, 20.0), kInf);    // points away
  EXPECT_EQ(cast_ray(g, {-2.0, 5.05}, 0.0, 5.0), kInf);           // enters, nothing within 5
}

TEST(CastRay, BadInputGivesNoReturnRatherThanACrash) {
  const OccupancyGrid g = walls();
  EXPECT_EQ(cast_ray(g, {std::nan(""), 1.0}, 0.0, 5.0), kInf);
  EXPECT_EQ(cast_ray(g, {1.0, 1.0}, kInf, 5.0), kInf);
  EXPECT_EQ(cast_ray(g, {1.0, 1.0}, 0.0, -1.0), kInf);
  EXPECT_EQ(cast_ray(OccupancyGrid{}, {1.0, 1.0}, 0.0, 5.0), kInf);
}

TEST(CastRay, MatchesABruteForceMarchOnARotatedGrid) {
  // Origin turned by 0.3 rad: the caster must work in the grid's frame.
  OccupancyGrid g(core::GridGeometry{60, 40, 0.05, {1.0, -2.0, 0.3}}, core::kFreeCost);
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<int> cx(0, 59);
  std::uniform_int_distribution<int> cy(0, 39);
  for (int i = 0; i < 150; ++i) {
    g.at({cx(rng), cy(rng)}) = core::kLethalCost;
  }
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int compared = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const core::Vec2 o = g.geometry().grid_to_world({u(rng) * 60.0, u(rng) * 40.0});
    if (is_occupied(*g.value_at(o))) {
      continue;
    }
    const double angle = u(rng) * core::kTwoPi;
    const double r = cast_ray(g, o, angle, 5.0);
    // March in 0.1 mm steps: the first occupied sample must lie right behind r.
    double march = kInf;
    for (double t = 0.0; t <= 5.0; t += 1e-4) {
      const auto v = g.value_at({o.x + t * std::cos(angle), o.y + t * std::sin(angle)});
      if (!v) {
        break;
      }
      if (is_occupied(*v)) {
        march = t;
        break;
      }
    }
    if (std::isinf(march)) {
      EXPECT_TRUE(std::isinf(r) || r > 5.0 - 1e-3) << trial;
    } else {
      EXPECT_NEAR(r, march, 2e-4) << trial;
      ++compared;
    }
  }
  EXPECT_GT(compared, 100);
}

TEST(CastScan, FillsALaserScanFromTheRobotPoseThroughTheMount) {
  const OccupancyGrid g = walls();
  LaserScan scan;
  scan.angle_min = -core::kPi / 2;
  scan.angle_increment = core::kPi / 2;
  scan.range_max = 20.0;
  scan.sensor_pose = {0.5, 0.0, 0.0};  // 0.5 m ahead of the base
  cast_scan(g, core::Pose2{4.55, 5.05, 0.0}, 3, scan);
  ASSERT_EQ(scan.ranges.size(), 3U);
  EXPECT_NEAR(scan.ranges[0], 2.95, 1e-9);  // right: y = 2.1
  EXPECT_NEAR(scan.ranges[1], 2.95, 1e-9);  // ahead from x = 5.05
  EXPECT_TRUE(std::isinf(scan.ranges[2]));  // left: open to the border
  const std::vector<double> angles{0.0, -core::kPi / 2};
  const std::vector<double> r = cast_scan(g, core::Pose2{5.05, 5.05, 0.0}, angles, 20.0);
  EXPECT_NEAR(r[0], 2.95, 1e-9);
  EXPECT_NEAR(r[1], 2.95, 1e-9);
}

}  // namespace
}  // namespace amr::localization
