#include "amr/sim/lidar.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "amr/core/cost_values.hpp"

namespace amr::sim {
namespace {

core::Grid<std::uint8_t> room() {
  core::GridGeometry g;
  g.width = 100;
  g.height = 100;
  g.resolution_m = 0.1;
  core::Grid<std::uint8_t> grid(g, core::kFreeCost);
  for (int i = 0; i < 100; ++i) {
    grid.at({99, i}) = core::kLethalCost;  // a wall at x = 9.9 .. 10 m
  }
  return grid;
}

TEST(RayDisc, HitsTheNearSideAndMissesBehindOrBeside) {
  const Disc d{{5.0, 0.0}, 0.5};
  EXPECT_NEAR(ray_disc({0.0, 0.0}, 0.0, d), 4.5, 1e-12);
  EXPECT_TRUE(std::isinf(ray_disc({0.0, 0.0}, std::numbers::pi, d)));
  EXPECT_TRUE(std::isinf(ray_disc({0.0, 1.0}, 0.0, d)));
  EXPECT_TRUE(std::isinf(ray_disc({5.0, 0.0}, 0.0, d))) << "from inside: no return";
}

TEST(SimLidar, SeesWallsAndOtherRobotsWithBoundedNoiseAndRepeats) {
  const auto grid = room();
  LidarConfig cfg;
  cfg.beams = 360;
  cfg.range_max_m = 12.0;
  cfg.noise_sigma_m = 0.01;
  SimLidar a(cfg, 7);
  SimLidar b(cfg, 7);
  localization::LaserScan sa;
  localization::LaserScan sb;
  const core::Pose2 pose{2.0, 5.0, 0.0};
  const std::vector<Disc> others{{{2.0, 7.0}, 0.3}};
  a.scan(grid, pose, others, sa);
  b.scan(grid, pose, others, sb);
  ASSERT_EQ(sa.ranges.size(), 360U);
  EXPECT_EQ(sa.ranges, sb.ranges) << "same seed, same scan";
  const auto beam_at = [&](double bearing) {
    return static_cast<std::size_t>(std::lround((bearing - sa.angle_min) / sa.angle_increment));
  };
  EXPECT_NEAR(sa.ranges[beam_at(0.0)], 7.9, 0.06);                   // the wall ahead
  EXPECT_NEAR(sa.ranges[beam_at(std::numbers::pi / 2)], 1.7, 0.06);  // the other robot
  EXPECT_NEAR(sa.bearing(beam_at(0.0)), 0.0, 1e-9);
  // Behind: the grid ends at x = 0 without a wall; leaving the map counts as a hit there.
  EXPECT_NEAR(sa.ranges[beam_at(-std::numbers::pi)], 2.0, 0.06);
}

}  // namespace
}  // namespace amr::sim
