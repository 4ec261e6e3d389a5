// Proves the compose step allocates nothing after warm-up: operator new is counted while
// LayeredCostmap::update() runs with all seven layers and changing inputs.
// Replacing the global allocation functions with malloc/free is intended here.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "amr/config/costmap_config.hpp"
#include "amr/costmap/costmap_builder.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  }
  if (void* p = std::malloc(n == 0 ? 1 : n)) {
    return p;
  }
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace amr::costmap {
namespace {

core::Nanoseconds ms(long long v) {
  return std::chrono::milliseconds(v);
}

void exercise(bool rolling) {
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
  const auto step = [&](int k, bool count) {
    const double x = 2.0 + 0.001 * k;  // stays inside one cell: the window does not move
    ASSERT_TRUE(m.set_robot_pose({x, 1.0, 0.3 * k}, 0.3, ms(10 + k)).ok());
    ASSERT_TRUE(
        h.fleet->set_robot_pose({RobotId::from("b"), {3.0 + 0.05 * k, 2.0, 0.0}, 0.3, ms(10 + k)})
            .ok());
    scan.stamp = ms(10 + k);
    ASSERT_TRUE(h.obstacle->set_scan(scan).ok());
    ASSERT_TRUE(h.region->set_grants(k % 2 == 0 ? held : free_state).ok());
    g_counting.store(count);
    const bool published = m.update(ms(10 + k));
    g_counting.store(false);
    EXPECT_TRUE(published);
  };
  for (int k = 0; k < 5; ++k) {
    step(k, false);  // warm-up: first use of every buffer
  }
  g_allocations.store(0);
  for (int k = 5; k < 40; ++k) {
    step(k, true);
  }
  EXPECT_EQ(g_allocations.load(), 0) << (rolling ? "rolling" : "global");
}

TEST(ComposeNoAlloc, GlobalCostmapWithAllSevenLayers) {
  exercise(false);
}
TEST(ComposeNoAlloc, RollingWindowThatDoesNotMove) {
  exercise(true);
}

}  // namespace
}  // namespace amr::costmap
