#include <gtest/gtest.h>

#include <utility>
#include <vector>

#include "amr/config/costmap_config.hpp"
#include "amr/costmap/costmap_builder.hpp"
#include "test_helpers.hpp"

namespace amr::costmap {
namespace {

using testing::geometry;
using testing::ms;

core::Grid<std::uint8_t> random_map(const core::GridGeometry& g, std::uint32_t seed) {
  core::Grid<std::uint8_t> map(g, 0);
  for (std::size_t i = 0; i < map.size(); ++i) {
    seed = seed * 1664525U + 1013904223U;
    const std::uint32_t r = seed >> 24;
    map[i] = r < 6 ? core::kLethalCost : (r < 9 ? core::kUnknownCost : 0);
  }
  return map;
}

TEST(LayeredCostmap, MasterIsTheMaximumOfTheLayers) {
  const auto g = geometry(30, 20, 0.1);
  config::CostmapConfig cfg;
  auto built = build_costmap(cfg, g, false, "me");
  LayeredCostmap& m = *built.costmap;
  ASSERT_EQ(m.layers().size(), 7U);
  ASSERT_TRUE(built.layers.static_layer->set_map(random_map(g, 7), ms(1)).ok());
  ASSERT_TRUE(
      built.layers.fleet->set_robot_pose({RobotId::from("b"), {1.0, 1.0, 0.0}, 0.3, ms(3)}).ok());
  core::Grid<std::uint8_t> mask(g, 0);
  mask.at({25, 15}) = core::kLethalCost;
  ASSERT_TRUE(built.layers.prohibition->set_mask(mask, ms(2)).ok());
  ASSERT_TRUE(m.set_robot_pose({2.0, 1.5, 0.0}, 0.3, ms(4)).ok());
  ASSERT_TRUE(m.update(ms(5)));
  const SnapshotHandle s = m.acquire();
  EXPECT_EQ(s->version(), 1U);
  EXPECT_EQ(s->newest_input(), ms(4));
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      std::uint8_t expected = 0;
      for (const Layer* l : m.layers()) {
        expected = std::max(expected, l->costs().at(x, y));
      }
      ASSERT_EQ(s->costs().at({x, y}), expected);
    }
  }
  EXPECT_EQ(s->costs().at({25, 15}), core::kLethalCost);
}

TEST(LayeredCostmap, RecomposesOnlyTheChangedBoundsAndSkipsWhenNothingChanged) {
  const auto g = geometry(100, 100, 0.05);
  LayeredCostmap m({g, false, "me"});
  auto& st = m.add_layer<StaticLayer>(true);
  auto& fleet = m.add_layer<FleetLayer>(0.2, 5.0, 10.0);
  ASSERT_TRUE(st.set_map(core::Grid<std::uint8_t>(g, 0), ms(1)).ok());
  ASSERT_TRUE(m.update(ms(1)));
  EXPECT_FALSE(m.update(ms(2)));  // no input: no new snapshot
  ASSERT_TRUE(fleet.set_robot_pose({RobotId::from("b"), {2.5, 2.5, 0.0}, 0.3, ms(3)}).ok());
  ASSERT_TRUE(m.update(ms(3)));
  EXPECT_GT(m.last_window().cell_count(), 0U);
  EXPECT_LT(m.last_window().cell_count(), 30U * 30U);  // only around the robot
  EXPECT_EQ(m.acquire()->version(), 2U);
  // Readers pinning older snapshots: the newest stays complete and correct.
  SnapshotHandle old = m.acquire();
  ASSERT_TRUE(fleet.set_robot_pose({RobotId::from("b"), {1.0, 1.0, 0.0}, 0.3, ms(4)}).ok());
  ASSERT_TRUE(m.update(ms(4)));
  EXPECT_EQ(old->costs().at({50, 50}), core::kLethalCost);
  const SnapshotHandle now = m.acquire();
  EXPECT_EQ(now->costs().at({50, 50}), 0);
  EXPECT_EQ(now->costs().at({20, 20}), core::kLethalCost);
}

TEST(LayeredCostmap, RollingWindowScrollsWithoutCopyAndMatchesAFreshWindow) {
  const auto map_g = geometry(300, 200, 0.05, {-2.0, 1.0, 0.0});
  const auto map = random_map(map_g, 99);
  config::CostmapConfig cfg;
  cfg.layers = {"static", "inflation", "fleet", "region"};
  cfg.local_width_m = 4.0;
  cfg.local_height_m = 3.0;
  cfg.local_resolution_m = 0.05;
  const RobotPose other{RobotId::from("b"), {4.0, 4.0, 0.0}, 0.3, ms(1)};
  const std::vector<core::Vec2> pts{{3.0, 2.0}, {5.0, 2.0}, {5.0, 3.0}};
  const std::vector<core::Region> regions{
      {"r", core::ConvexPolygon::from_points(pts).value(), 0.3, {}}};
  const auto make = [&](core::Pose2 start) {
    auto b = build_costmap(cfg, map_g, true, "me");
    EXPECT_TRUE(b.layers.static_layer->set_map(map, ms(1)).ok());
    EXPECT_TRUE(b.layers.fleet->set_robot_pose(other).ok());
    EXPECT_TRUE(b.layers.region->set_regions(regions, ms(1)).ok());
    EXPECT_TRUE(b.costmap->set_robot_pose(start, 0.3, ms(1)).ok());
    b.costmap->update(ms(2));
    return b;
  };
  auto moving = make({3.0, 3.0, 0.0});
  for (const core::Pose2 p :
       {core::Pose2{3.12, 3.04, 0.0}, core::Pose2{3.9, 3.5, 0.0}, core::Pose2{3.3, 2.6, 0.0},
        core::Pose2{9.0, 6.0, 0.0}, core::Pose2{8.7, 6.2, 0.0}}) {
    ASSERT_TRUE(moving.costmap->set_robot_pose(p, 0.3, ms(3)).ok());
    moving.costmap->update(ms(3));
    auto fresh = make(p);
    const SnapshotHandle a = moving.costmap->acquire();
    const SnapshotHandle b = fresh.costmap->acquire();
    ASSERT_TRUE(a->costs().geometry().same_as(b->costs().geometry()));
    for (std::size_t i = 0; i < a->costs().size(); ++i) {
      const core::Cell c = a->costs().geometry().cell_of_index(i);
      ASSERT_EQ(a->costs()[i], b->costs()[i])
          << "at " << p.x << ", " << p.y << " cell " << c.x << ", " << c.y << " layers "
          << int(moving.costmap->layers()[0]->costs().at(c.x, c.y)) << " "
          << int(fresh.costmap->layers()[0]->costs().at(c.x, c.y)) << " / "
          << int(moving.costmap->layers()[1]->costs().at(c.x, c.y)) << " "
          << int(fresh.costmap->layers()[1]->costs().at(c.x, c.y));
    }
  }
}

TEST(LayeredCostmap, IncrementalInflationAfterWindowMovesEqualsFullReinflation) {
  const auto map_g = geometry(400, 300, 0.05, {-2.0, 1.0, 0.0});
  const auto map = random_map(map_g, 7);
  config::CostmapConfig cfg;
  cfg.layers = {"static", "obstacle", "inflation"};
  cfg.local_width_m = 8.0;  // 160 x 120 cells; the inflation radius is 11 cells
  cfg.local_height_m = 6.0;
  const auto make = [&](bool full) {
    auto b = build_costmap(cfg, map_g, true, "me");
    b.layers.inflation->set_full_recompute(full);
    EXPECT_TRUE(b.layers.static_layer->set_map(map, ms(1)).ok());
    EXPECT_TRUE(b.costmap->set_robot_pose({5.0, 6.0, 0.0}, 0.3, ms(1)).ok());
    b.costmap->update(ms(2));
    return b;
  };
  auto incremental = make(false);
  auto full = make(true);
  const std::size_t window_cells = incremental.costmap->geometry().cell_count();
  // Moves in all eight directions by 1..3 cells, a jump, and scans that add lethal cells
  // inside the window while it moves.
  const std::vector<std::pair<double, double>> steps{
      {0.05, 0.0},    {0.05, 0.05}, {0.0, 0.05},   {-0.05, 0.05}, {-0.05, 0.0},
      {-0.05, -0.05}, {0.0, -0.05}, {0.05, -0.05}, {0.15, 0.0},   {0.0, -0.12},
      {0.11, 0.1},    {6.0, 2.0},   {0.05, 0.0},   {-0.1, 0.05}};
  core::Pose2 pose{5.0, 6.0, 0.0};
  long long t = 3;
  std::size_t moves_incremental = 0;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    pose.x += steps[i].first;
    pose.y += steps[i].second;
    LaserScan scan;
    scan.sensor_pose = pose;
    scan.stamp = ms(t);
    scan.ranges_m = {0.8F + 0.05F * static_cast<float>(i), 1.2F};
    scan.angles_rad = {0.4F * static_cast<float>(i), -1.0F};
    for (auto* b : {&incremental, &full}) {
      ASSERT_TRUE(b->costmap->set_robot_pose(pose, 0.3, ms(t)).ok());
      if (i % 3 == 1) {
        ASSERT_TRUE(b->layers.obstacle->set_scan(scan).ok());
      }
      b->costmap->update(ms(t));
    }
    ++t;
    const LayerGrid& a = incremental.layers.inflation->costs();
    const LayerGrid& f = full.layers.inflation->costs();
    for (int y = 0; y < a.height(); ++y) {
      for (int x = 0; x < a.width(); ++x) {
        ASSERT_EQ(a.at(x, y), f.at(x, y)) << "step " << i << " cell " << x << ", " << y;
      }
    }
    EXPECT_EQ(incremental.costmap->acquire()->costs().cells(),
              full.costmap->acquire()->costs().cells());
    EXPECT_EQ(full.layers.inflation->last_inflated_cells(), window_cells) << i;
    if (incremental.layers.inflation->last_inflated_cells() < window_cells / 2) {
      ++moves_incremental;
    }
  }
  // Every move but the jump re-inflated less than half the window.
  EXPECT_GE(moves_incremental, steps.size() - 1);
}

}  // namespace
}  // namespace amr::costmap
