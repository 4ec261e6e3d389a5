#include <gtest/gtest.h>

#include <cmath>

#include "amr/config/costmap_config.hpp"
#include "amr/costmap/costmap_builder.hpp"
#include "amr/costmap/fleet_layer.hpp"
#include "amr/costmap/inflation_layer.hpp"
#include "amr/costmap/obstacle_layer.hpp"
#include "amr/costmap/prohibition_layer.hpp"
#include "amr/costmap/region_layer.hpp"
#include "amr/costmap/static_layer.hpp"
#include "test_helpers.hpp"

namespace amr::costmap {
namespace {

using testing::geometry;
using testing::master_at;
using testing::ms;

TEST(StaticLayer, SamplesMapAndHandlesUnknown) {
  const auto g = geometry(4, 3, 0.5, {1.0, 2.0, 0.0});
  for (const bool track : {true, false}) {
    LayeredCostmap m({g, false, "me"});
    auto& layer = m.add_layer<StaticLayer>(track);
    core::Grid<std::uint8_t> map(g, 0);
    map.at({1, 2}) = core::kLethalCost;
    map.at({3, 0}) = core::kUnknownCost;
    ASSERT_TRUE(layer.set_map(map, ms(5)).ok());
    ASSERT_TRUE(m.update(ms(10)));
    EXPECT_EQ(master_at(m, 1, 2), core::kLethalCost);
    EXPECT_EQ(master_at(m, 3, 0), track ? core::kUnknownCost : core::kFreeCost);
    EXPECT_EQ(master_at(m, 0, 0), core::kFreeCost);
    EXPECT_EQ(m.acquire()->newest_input(), ms(5));
  }
}

TEST(ObstacleLayer, MarksHitsClearsBeamsAndRespectsRanges) {
  const auto g = geometry(100, 100, 0.1);
  LayeredCostmap m({g, false, "me"});
  auto& layer = m.add_layer<ObstacleLayer>(2.5, 3.0);
  LaserScan scan;
  scan.sensor_pose = {5.05, 5.05, 0.0};
  scan.ranges_m = {2.0F, 2.9F, std::nanf("")};
  scan.angles_rad = {0.0F, static_cast<float>(M_PI / 2), static_cast<float>(M_PI)};
  scan.range_max_m = 10.0F;
  ASSERT_TRUE(layer.set_scan(scan).ok());
  m.update(ms(1));
  EXPECT_EQ(master_at(m, 70, 50), core::kLethalCost);  // 5.05 + 2.0 = 7.05 -> cell 70
  EXPECT_EQ(master_at(m, 50, 79), core::kFreeCost);    // 2.9 m > max_obstacle_range 2.5
  // Mark something, then a beam through it clears it.
  ASSERT_TRUE(layer
                  .set_scan([&] {
                    LaserScan s = scan;
                    s.ranges_m = {1.0F, 1.0F, 1.0F};
                    return s;
                  }())
                  .ok());
  m.update(ms(2));
  EXPECT_EQ(master_at(m, 60, 50), core::kLethalCost);
  EXPECT_EQ(master_at(m, 70, 50), core::kLethalCost);  // not on the shorter beam: stays
  ASSERT_TRUE(layer.set_scan(scan).ok());
  m.update(ms(3));
  EXPECT_EQ(master_at(m, 60, 50), core::kFreeCost);  // cleared by the 2.0 m beam
  EXPECT_EQ(master_at(m, 40, 50), core::kFreeCost);  // NaN beam clears up to 3 m
}

TEST(ObstacleLayer, ClearRequestForgetsMarksTheLidarCannotSeeAgain) {
  const auto g = geometry(100, 100, 0.1);
  LayeredCostmap m({g, false, "me"});
  auto& layer = m.add_layer<ObstacleLayer>(2.5, 3.0);
  LaserScan scan;
  scan.sensor_pose = {5.05, 5.05, 0.0};
  scan.ranges_m = {2.0F};
  scan.angles_rad = {0.0F};
  scan.range_max_m = 10.0F;
  ASSERT_TRUE(layer.set_scan(scan).ok());
  m.update(ms(1));
  ASSERT_EQ(master_at(m, 70, 50), core::kLethalCost);
  layer.request_clear();  // any thread; takes effect at the next composition
  EXPECT_TRUE(m.update(ms(2)));
  EXPECT_EQ(master_at(m, 70, 50), core::kFreeCost);
  ASSERT_TRUE(layer.set_scan(scan).ok());  // a real obstacle comes back with the next scan
  m.update(ms(3));
  EXPECT_EQ(master_at(m, 70, 50), core::kLethalCost);
}

TEST(InflationLayer, MatchesNav2DecayAroundALethalCell) {
  const auto g = geometry(41, 41, 0.05);
  LayeredCostmap m({g, false, "me"});
  auto& st = m.add_layer<StaticLayer>(true);
  auto& inf = m.add_layer<InflationLayer>(0.55, 3.0, 0.3);
  core::Grid<std::uint8_t> map(g, 0);
  map.at({20, 20}) = core::kLethalCost;
  ASSERT_TRUE(st.set_map(map, ms(1)).ok());
  m.update(ms(1));
  for (int y = 0; y < 41; ++y) {
    for (int x = 0; x < 41; ++x) {
      const double d = std::hypot(x - 20.0, y - 20.0);
      std::uint8_t expected = 0;
      if (d == 0.0) {
        expected = 254;
      } else if (d <= 11.0) {  // cell_inflation_radius = ceil(0.55 / 0.05)
        const double dm = d * 0.05;
        expected = dm <= 0.3 ? 253 : static_cast<std::uint8_t>(252.0 * std::exp(-3.0 * (dm - 0.3)));
      }
      ASSERT_EQ(master_at(m, x, y), expected) << x << "," << y;
    }
  }
  EXPECT_EQ(inf.cost_at(0.3), 253);
}

TEST(InflationLayer, IncrementalEqualsFullRecompute) {
  const auto g = geometry(120, 90, 0.05);
  core::Grid<std::uint8_t> map(g, 0);
  std::uint32_t seed = 12345;
  for (std::size_t i = 0; i < map.size(); ++i) {
    seed = seed * 1664525U + 1013904223U;
    map[i] = (seed >> 24) < 8 ? core::kLethalCost : 0;
  }
  LayeredCostmap a({g, false, "me"});
  auto& sa = a.add_layer<StaticLayer>(true);
  auto& oa = a.add_layer<ObstacleLayer>(2.5, 3.0);
  a.add_layer<InflationLayer>(0.55, 3.0, 0.3);
  ASSERT_TRUE(sa.set_map(map, ms(1)).ok());
  a.update(ms(1));
  LaserScan scan;
  scan.sensor_pose = {3.0, 2.0, 0.0};
  scan.ranges_m = {1.0F};
  scan.angles_rad = {0.3F};
  ASSERT_TRUE(oa.set_scan(scan).ok());
  a.update(ms(2));
  EXPECT_LT(a.last_window().cell_count(), g.cell_count());  // incremental
  // Reference: the same inputs composed from scratch.
  LayeredCostmap b({g, false, "me"});
  auto& sb = b.add_layer<StaticLayer>(true);
  auto& ob = b.add_layer<ObstacleLayer>(2.5, 3.0);
  b.add_layer<InflationLayer>(0.55, 3.0, 0.3);
  ASSERT_TRUE(sb.set_map(map, ms(1)).ok());
  ASSERT_TRUE(ob.set_scan(scan).ok());
  b.update(ms(2));
  EXPECT_EQ(a.acquire()->costs().cells(), b.acquire()->costs().cells());
}

TEST(ProhibitionLayer, MasksAtConfiguredCostAndLetsARobotInsideOut) {
  const auto g = geometry(20, 10, 0.1);
  LayeredCostmap m({g, false, "me"});
  auto& p = m.add_layer<ProhibitionLayer>(254);
  p.set_reference_geometry(g);
  core::Grid<std::uint8_t> mask(g, 0);
  for (int y = 2; y < 8; ++y) {
    for (int x = 5; x < 10; ++x) {
      mask.at({x, y}) = core::kLethalCost;
    }
  }
  mask.at({15, 5}) = core::kLethalCost;  // a separate zone
  mask.at({0, 0}) = core::kUnknownCost;  // unknown mask cells cost nothing
  ASSERT_TRUE(p.set_mask(mask, ms(1)).ok());
  ASSERT_TRUE(m.set_robot_pose({0.05, 0.05, 0.0}, 0.3, ms(1)).ok());
  m.update(ms(1));
  EXPECT_EQ(master_at(m, 6, 4), 254);
  EXPECT_EQ(master_at(m, 0, 0), 0);
  // The robot finds itself inside: its zone becomes crossable, the other zone does not.
  ASSERT_TRUE(m.set_robot_pose({0.75, 0.45, 0.0}, 0.3, ms(2)).ok());
  m.update(ms(2));
  EXPECT_EQ(master_at(m, 6, 4), ProhibitionLayer::kDefaultEscapeCost);
  EXPECT_EQ(master_at(m, 9, 7), ProhibitionLayer::kDefaultEscapeCost);
  EXPECT_EQ(master_at(m, 15, 5), 254);
  // Out again: the zone is forbidden again.
  ASSERT_TRUE(m.set_robot_pose({1.5, 0.05, 0.0}, 0.3, ms(3)).ok());
  m.update(ms(3));
  EXPECT_EQ(master_at(m, 6, 4), 254);
  // A lower configured cost ("non-maximum level").
  LayeredCostmap low({g, false, "me"});
  auto& pl = low.add_layer<ProhibitionLayer>(200);
  ASSERT_TRUE(pl.set_mask(mask, ms(1)).ok());
  low.update(ms(1));
  EXPECT_EQ(master_at(low, 6, 4), 200);
}

TEST(FleetLayer, DrawsOthersNeverItselfAndDropsStalePoses) {
  const auto g = geometry(60, 60, 0.05);
  LayeredCostmap m({g, false, "me"});
  auto& f = m.add_layer<FleetLayer>(0.6, 5.0, 1.0);
  RobotPose other{RobotId::from("amr_b"), {1.5, 1.5, 0.0}, 0.3, ms(100)};
  RobotPose self{RobotId::from("me"), {0.5, 0.5, 0.0}, 0.3, ms(100)};
  ASSERT_TRUE(f.set_robot_pose(other).ok());
  ASSERT_TRUE(f.set_robot_pose(self).ok());
  ASSERT_TRUE(m.set_robot_pose(self.pose, 0.3, ms(100)).ok());
  m.update(ms(200));
  const SnapshotHandle s = m.acquire();
  for (int y = 0; y < 60; ++y) {
    for (int x = 0; x < 60; ++x) {
      const core::Vec2 c = g.cell_center({x, y});
      const double d = std::hypot(c.x - 1.5, c.y - 1.5);
      ASSERT_EQ(s->costs().at({x, y}), f.cost_at(d, 0.3)) << x << "," << y;
    }
  }
  EXPECT_EQ(f.cost_at(0.3, 0.3), 254);
  EXPECT_EQ(f.cost_at(0.3001, 0.3), 251);
  EXPECT_EQ(f.cost_at(0.95, 0.3), 0);
  EXPECT_GT(f.cost_at(0.6, 0.3), f.cost_at(0.7, 0.3));
  EXPECT_EQ(s->costs().at({10, 10}), 0);  // itself: nothing
  // No new pose for longer than the timeout: it fades out.
  m.update(ms(1200));
  EXPECT_EQ(master_at(m, 30, 30), 0);
}

// A site of a hundred robots (the scale issue): the hundredth id is still drawn, and only
// more ids than kMaxRobots are refused (the robot's previous poses stay).
TEST(FleetLayer, AHundredRobotSiteIsDrawnWholeAndOnlyMoreThanTheMaximumIsRefused) {
  const auto g = geometry(60, 60, 0.05);
  LayeredCostmap m({g, false, "me"});
  auto& f = m.add_layer<FleetLayer>(0.6, 5.0, 10.0);
  for (int r = 0; r < 99; ++r) {  // far outside this 3 m window
    ASSERT_TRUE(
        f.set_robot_pose(
             {RobotId::from("far_" + std::to_string(r)), {50.0 + r, 50.0, 0.0}, 0.3, ms(100)})
            .ok())
        << r;
  }
  ASSERT_TRUE(f.set_robot_pose({RobotId::from("near"), {1.5, 1.5, 0.0}, 0.3, ms(100)}).ok());
  m.update(ms(200));
  EXPECT_EQ(master_at(m, 30, 30), core::kLethalCost);
  for (std::size_t r = 100; r < FleetLayer::kMaxRobots; ++r) {
    ASSERT_TRUE(f.set_robot_pose(
                     {RobotId::from("more_" + std::to_string(r)), {60.0, 60.0, 0.0}, 0.3, ms(100)})
                    .ok());
  }
  const auto refused =
      f.set_robot_pose({RobotId::from("one_too_many"), {1.0, 1.0, 0.0}, 0.3, ms(100)});
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("more than 256 robots"), std::string::npos);
  m.update(ms(300));
  EXPECT_EQ(master_at(m, 30, 30), core::kLethalCost);
  EXPECT_LT(master_at(m, 20, 20), core::kLethalCost) << "the refused robot is not drawn";
}

TEST(FleetLayer, StalePosesFadeOutOverTheConfiguredTimeThenGo) {
  const auto g = geometry(60, 60, 0.05);
  LayeredCostmap m({g, false, "me"});
  auto& f = m.add_layer<FleetLayer>(0.6, 5.0, /*stale_timeout_s=*/1.0, /*fade_s=*/1.0);
  ASSERT_TRUE(f.set_robot_pose({RobotId::from("amr_b"), {1.5, 1.5, 0.0}, 0.3, ms(100)}).ok());
  const auto expect_level = [&](int level) {
    const SnapshotHandle s = m.acquire();
    for (int y = 0; y < 60; ++y) {
      for (int x = 0; x < 60; ++x) {
        const core::Vec2 c = g.cell_center({x, y});
        const double d = std::hypot(c.x - 1.5, c.y - 1.5);
        ASSERT_EQ(s->costs().at({x, y}), f.faded_cost_at(d, 0.3, level))
            << x << "," << y << " level " << level;
      }
    }
  };
  m.update(ms(200));
  expect_level(FleetLayer::kFadeSteps);
  m.update(ms(1100));  // exactly the timeout: still fresh
  expect_level(FleetLayer::kFadeSteps);
  int previous = core::kLethalCost;
  for (const long long t : {1350LL, 1600LL, 1850LL, 2090LL}) {
    m.update(ms(t));
    const int level = f.fade_level(ms(t - 100));
    EXPECT_LT(level, FleetLayer::kFadeSteps);
    EXPECT_GT(level, 0);
    expect_level(level);
    const int centre = master_at(m, 30, 30);
    EXPECT_LT(centre, previous) << t;  // strictly decreasing, no longer lethal
    previous = centre;
  }
  m.update(ms(2100));  // timeout + fade: removed
  expect_level(0);
  EXPECT_EQ(master_at(m, 30, 30), 0);
  // A new pose brings it back at full cost.
  ASSERT_TRUE(f.set_robot_pose({RobotId::from("amr_b"), {1.5, 1.5, 0.0}, 0.3, ms(2200)}).ok());
  m.update(ms(2200));
  expect_level(FleetLayer::kFadeSteps);
}

TEST(FleetLayer, FadeLevelsAndCosts) {
  const FleetLayer f(0.6, 5.0, 1.0, 2.0);
  EXPECT_EQ(f.fade_level(ms(0)), FleetLayer::kFadeSteps);
  EXPECT_EQ(f.fade_level(ms(1000)), FleetLayer::kFadeSteps);
  EXPECT_EQ(f.fade_level(ms(1001)), FleetLayer::kFadeSteps);  // rounded up to whole steps
  EXPECT_EQ(f.fade_level(ms(2000)), FleetLayer::kFadeSteps / 2);
  EXPECT_EQ(f.fade_level(ms(2999)), 1);
  EXPECT_EQ(f.fade_level(ms(3000)), 0);
  EXPECT_EQ(f.fade_level(ms(-5)), FleetLayer::kFadeSteps);  // stamp ahead of the clock
  EXPECT_EQ(f.faded_cost_at(0.0, 0.3, FleetLayer::kFadeSteps), core::kLethalCost);
  EXPECT_EQ(f.faded_cost_at(0.0, 0.3, FleetLayer::kFadeSteps / 2), 127);
  EXPECT_EQ(f.faded_cost_at(0.0, 0.3, 0), 0);
  // Without a fade time a stale pose goes at once.
  const FleetLayer at_once(0.6, 5.0, 1.0, 0.0);
  EXPECT_EQ(at_once.fade_level(ms(1000)), FleetLayer::kFadeSteps);
  EXPECT_EQ(at_once.fade_level(ms(1001)), 0);
}

TEST(FleetLayer, FadeTimeComesFromTheCostmapConfig) {
  config::CostmapConfig cfg;
  cfg.layers = {"fleet"};
  cfg.fleet.stale_timeout_s = 0.5;
  cfg.fleet.fade_s = 3.0;
  auto built = build_costmap(cfg, geometry(40, 40, 0.05), false, "me");
  ASSERT_NE(built.layers.fleet, nullptr);
  EXPECT_EQ(built.layers.fleet->fade_level(ms(2000)), FleetLayer::kFadeSteps / 2);
  EXPECT_EQ(built.layers.fleet->fade_level(ms(3500)), 0);
}

TEST(RegionLayer, LethalUnlessHeldByThisRobot) {
  const auto g = geometry(40, 40, 0.1);
  LayeredCostmap m({g, false, "me"});
  auto& r = m.add_layer<RegionLayer>();
  const std::vector<core::Vec2> pts{{1.0, 1.0}, {2.0, 1.0}, {2.0, 2.0}, {1.0, 2.0}};
  const std::vector<core::Vec2> pts2{{3.0, 3.0}, {3.5, 3.0}, {3.5, 3.5}};
  std::vector<core::Region> regions{
      {"narrow", core::ConvexPolygon::from_points(pts).value(), 0.3, {}},
      {"cell", core::ConvexPolygon::from_points(pts2).value(), 0.3, {}}};
  ASSERT_TRUE(r.set_regions(regions, ms(1)).ok());
  m.update(ms(1));
  EXPECT_EQ(master_at(m, 15, 15), 254);  // not granted to me
  EXPECT_EQ(master_at(m, 33, 31), 254);
  EXPECT_EQ(master_at(m, 25, 25), 0);  // outside every region
  ASSERT_TRUE(r.set_grants({{"narrow"}, {"cell"}, ms(2)}).ok());
  m.update(ms(2));
  EXPECT_EQ(master_at(m, 15, 15), 0);    // held by me
  EXPECT_EQ(master_at(m, 33, 31), 254);  // held by another robot
  EXPECT_EQ(m.acquire()->newest_input(), ms(2));
  ASSERT_TRUE(r.set_grants({{}, {"narrow"}, ms(3)}).ok());
  m.update(ms(3));
  EXPECT_EQ(master_at(m, 15, 15), 254);
  EXPECT_EQ(master_at(m, 33, 31), 254);  // released by the other, not granted to me
}

}  // namespace
}  // namespace amr::costmap
