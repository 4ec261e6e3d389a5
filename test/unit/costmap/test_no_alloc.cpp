// Proves the compose step allocates nothing after warm-up: operator new is counted (this
// thread, amr_test_alloc_counter) while LayeredCostmap::update() runs with all seven layers
// and changing inputs, for a global costmap and for a rolling window standing still or moving.
#include <gtest/gtest.h>

#include "amr/config/costmap_config.hpp"
#include "amr/costmap/costmap_builder.hpp"
#include "amr/test_support/alloc_counter.hpp"

namespace amr::costmap {
namespace {

core::Nanoseconds ms(long long v) {
  return std::chrono::milliseconds(v);
}

int* volatile g_sink = nullptr;

enum class Motion { within_a_cell, across_cells };

void exercise(bool rolling, Motion motion) {
  core::GridGeometry g{200, 160, 0.05, {-1.0, -2.0, 0.0}};
  config::CostmapConfig cfg;
  cfg.local_width_m = 4.0;
  cfg.local_height_m = 4.0;
  auto built = build_costmap(cfg, g, rolling, "me");
  LayeredCostmap& m = *built.costmap;
  const LayerHandles& h = built.layers;
  core::Grid<std::uint8_t> map(g, 0);
  for (std::size_t i = 0; i < map.size(); i += 37) {
    map[i] = core::kLethalCost;
  }
  ASSERT_TRUE(h.static_layer->set_map(map, ms(1)).ok());
  ASSERT_TRUE(h.prohibition->set_mask(map, ms(1)).ok());
  core::Grid<std::uint16_t> lanes(g, 9000);
  ASSERT_TRUE(h.lane->set_lanes(lanes, ms(1)).ok());
  const std::vector<core::Vec2> pts{{1.0, 1.0}, {2.0, 1.0}, {2.0, 2.0}};
  ASSERT_TRUE(
      h.region->set_regions({{"r", core::ConvexPolygon::from_points(pts).value(), 0.2, {}}}, ms(1))
          .ok());
  LaserScan scan;
  scan.sensor_pose = {2.0, 1.0, 0.0};
  for (int i = 0; i < 360; ++i) {
    scan.ranges_m.push_back(1.5F + 0.001F * static_cast<float>(i));
    scan.angles_rad.push_back(static_cast<float>(i) * 0.01745F);
  }
  const GrantState held{{"r"}, {}, ms(1)};
  const GrantState free_state{{}, {"r"}, ms(1)};
  std::uint64_t allocations = 0;
  const auto step = [&](int k, bool count) {
    // Within a cell the window stays put; across cells it scrolls by 1-2 cells in x and y
    // (diagonal moves expose an L of new cells), and every 10th step jumps a whole window.
    double x = 2.0 + 0.001 * k;
    double y = 1.0;
    if (motion == Motion::across_cells) {
      x = 2.0 + 0.06 * k + (k % 10 == 9 ? 5.0 : 0.0);
      y = 1.0 + 0.03 * k;
    }
    ASSERT_TRUE(m.set_robot_pose({x, y, 0.3 * k}, 0.3, ms(10 + k)).ok());
    ASSERT_TRUE(
        h.fleet->set_robot_pose({RobotId::from("b"), {3.0 + 0.05 * k, 2.0, 0.0}, 0.3, ms(10 + k)})
            .ok());
    scan.stamp = ms(10 + k);
    ASSERT_TRUE(h.obstacle->set_scan(scan).ok());
    ASSERT_TRUE(h.region->set_grants(k % 2 == 0 ? held : free_state).ok());
    const test_support::AllocationCounter counter;
    const bool published = m.update(ms(10 + k));
    if (count) {
      allocations += counter.count();
    }
    EXPECT_TRUE(published);
  };
  for (int k = 0; k < 5; ++k) {
    step(k, false);  // warm-up: first use of every buffer
  }
  const core::GridGeometry before = m.geometry();
  for (int k = 5; k < 40; ++k) {
    step(k, true);
  }
  EXPECT_EQ(allocations, 0U) << (rolling ? "rolling" : "global");
  if (motion == Motion::across_cells) {
    EXPECT_FALSE(m.geometry().same_as(before));  // the window really moved
    EXPECT_TRUE(m.acquire()->costs().geometry().same_as(m.geometry()));
  } else {
    EXPECT_TRUE(m.geometry().same_as(before));
  }
}

TEST(ComposeNoAlloc, GlobalCostmapWithAllSevenLayers) {
  exercise(false, Motion::within_a_cell);
}
TEST(ComposeNoAlloc, RollingWindowThatDoesNotMove) {
  exercise(true, Motion::within_a_cell);
}
TEST(ComposeNoAlloc, RollingWindowThatMovesEveryStep) {
  exercise(true, Motion::across_cells);
}

TEST(ComposeNoAlloc, CounterSeesAnAllocation) {
  const test_support::AllocationCounter counter;
  g_sink = new int(3);  // stored through a volatile pointer: the compiler cannot elide it
  const std::uint64_t seen = counter.count();
  delete g_sink;
  EXPECT_EQ(seen, 1U);
}

}  // namespace
}  // namespace amr::costmap
