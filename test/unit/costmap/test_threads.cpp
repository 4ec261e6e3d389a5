// Writers (fleet poses, grants) and readers (planner-like) at full speed against the compose
// thread: every snapshot a reader sees must be complete and self-consistent (checksums), with
// versions and input stamps that never go backwards. Runs under ThreadSanitizer.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <thread>

#include "amr/costmap/costmap_runner.hpp"
#include "amr/costmap/fleet_layer.hpp"
#include "amr/costmap/region_layer.hpp"

namespace amr::costmap {
namespace {

constexpr int kTrack = 40;
constexpr double kRes = 0.1;

core::Pose2 pose_for(long long k) {
  const int cx = 20 + static_cast<int>(k % kTrack);
  return {(cx + 0.5) * kRes, 2.05, 0.0};
}

TEST(CostmapThreads, NoTornSnapshotUnderConcurrentWritersAndReaders) {
  const core::GridGeometry g{100, 60, kRes, {}};
  LayeredCostmap m({g, false, "me"});
  auto& fleet = m.add_layer<FleetLayer>(0.4, 5.0, 1e9);
  auto& region = m.add_layer<RegionLayer>();
  const std::vector<core::Vec2> pts{{1.0, 4.0}, {3.0, 4.0}, {3.0, 5.5}, {1.0, 5.5}};
  ASSERT_TRUE(region
                  .set_regions({{"r", core::ConvexPolygon::from_points(pts).value(), 0.2, {}}},
                               core::Nanoseconds{0})
                  .ok());
  const CellWindow region_box{10, 40, 30, 55};
  int region_cells = 0;
  for (int y = region_box.y0; y < region_box.y1; ++y) {
    for (int x = region_box.x0; x < region_box.x1; ++x) {
      region_cells +=
          pts.size() > 0 && core::ConvexPolygon::from_points(pts)->contains(g.cell_center({x, y}))
              ? 1
              : 0;
    }
  }
  ASSERT_GT(region_cells, 0);
  ASSERT_TRUE(
      fleet.set_robot_pose({RobotId::from("b"), pose_for(1), 0.23, std::chrono::milliseconds(1)})
          .ok());
  core::SteadyClock clock;
  CostmapRunner runner(m, clock, 20000.0, 1000.0);
  runner.start();

  std::atomic<bool> stop{false};
  std::thread pose_writer([&] {
    for (long long k = 2; !stop.load(std::memory_order_relaxed); ++k) {
      EXPECT_TRUE(
          fleet
              .set_robot_pose({RobotId::from("b"), pose_for(k), 0.23, std::chrono::milliseconds(k)})
              .ok());
    }
  });
  std::thread grant_writer([&] {
    for (long long k = 0; !stop.load(std::memory_order_relaxed); ++k) {
      GrantState s;
      if (k % 2 == 0) {
        s.held_by_me = {"r"};
      }
      EXPECT_TRUE(region.set_grants(std::move(s)).ok());
      std::this_thread::yield();
    }
  });
  std::atomic<long> checked{0};
  std::atomic<long> torn{0};
  const auto reader = [&] {
    std::uint64_t last_version = 0;
    core::Nanoseconds last_stamp{0};
    while (!stop.load(std::memory_order_relaxed)) {
      const SnapshotHandle s = m.acquire();
      if (s->version() == 0) {
        continue;
      }
      if (s->version() < last_version || s->newest_input() < last_stamp) {
        torn.fetch_add(1);
      }
      last_version = s->version();
      last_stamp = s->newest_input();
      // The disc must be exactly the one of the newest pose the snapshot claims to contain.
      const long long k =
          std::chrono::duration_cast<std::chrono::milliseconds>(s->newest_input()).count();
      const core::Pose2 p = pose_for(k);
      long expected = 0;
      long actual = 0;
      for (int y = 0; y < g.height; ++y) {
        for (int x = 0; x < g.width; ++x) {
          const std::uint8_t c = s->costs().at({x, y});
          const bool in_region =
              x >= region_box.x0 && x < region_box.x1 && y >= region_box.y0 && y < region_box.y1;
          if (in_region) {
            continue;
          }
          const core::Vec2 cc = g.cell_center({x, y});
          expected += fleet.cost_at(std::hypot(cc.x - p.x, cc.y - p.y), 0.23);
          actual += c;
        }
      }
      long region_sum = 0;
      for (int y = region_box.y0; y < region_box.y1; ++y) {
        for (int x = region_box.x0; x < region_box.x1; ++x) {
          region_sum += s->costs().at({x, y});
        }
      }
      if (actual != expected || (region_sum != 0 && region_sum != 254L * region_cells)) {
        torn.fetch_add(1);
      }
      checked.fetch_add(1);
    }
  };
  std::thread r1(reader);
  std::thread r2(reader);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  stop.store(true);
  pose_writer.join();
  grant_writer.join();
  r1.join();
  r2.join();
  runner.stop();
  EXPECT_EQ(torn.load(), 0);
  EXPECT_GT(checked.load(), 10);
  EXPECT_GT(runner.compositions(), 10U);
}

TEST(CostmapThreads, RunnerComposesOnInputWithoutWaitingForTheTick) {
  const core::GridGeometry g{50, 50, 0.1, {}};
  LayeredCostmap m({g, false, "me"});
  auto& fleet = m.add_layer<FleetLayer>(0.2, 5.0, 1e9);
  core::SteadyClock clock;
  CostmapRunner runner(m, clock, 1000.0, 0.2);  // tick every 5 s
  runner.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const std::uint64_t before = m.snapshots().latest_version();
  ASSERT_TRUE(fleet.set_robot_pose({RobotId::from("b"), {2.0, 2.0, 0.0}, 0.3, clock.now()}).ok());
  const auto t0 = std::chrono::steady_clock::now();
  while (m.snapshots().latest_version() == before &&
         std::chrono::steady_clock::now() - t0 < std::chrono::seconds(3)) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  const auto waited = std::chrono::steady_clock::now() - t0;
  runner.stop();
  EXPECT_GT(m.snapshots().latest_version(), before);
  EXPECT_LT(waited, std::chrono::seconds(2));  // far below the 5 s tick: event-driven
  EXPECT_EQ(m.acquire()->costs().at({20, 20}), core::kLethalCost);
}

// The cap is a token bucket: an input right after a composition (here: the first one, with a
// cap of one composition per 2 s) is composed at once, not 2 s later.
TEST(CostmapThreads, RunnerComposesAnIsolatedInputRightAfterAComposition) {
  const core::GridGeometry g{50, 50, 0.1, {}};
  LayeredCostmap m({g, false, "me"});
  auto& fleet = m.add_layer<FleetLayer>(0.2, 5.0, 1e9);
  core::SteadyClock clock;
  CostmapRunner runner(m, clock, 0.5, 0.1);  // cap: 1 per 2 s on average; tick every 10 s
  runner.start();
  const auto t_start = std::chrono::steady_clock::now();
  while (runner.compositions() == 0 &&
         std::chrono::steady_clock::now() - t_start < std::chrono::seconds(5)) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  ASSERT_EQ(runner.compositions(), 1U);
  const std::uint64_t before = m.snapshots().latest_version();
  ASSERT_TRUE(fleet.set_robot_pose({RobotId::from("b"), {2.0, 2.0, 0.0}, 0.3, clock.now()}).ok());
  const auto t0 = std::chrono::steady_clock::now();
  while (m.snapshots().latest_version() == before &&
         std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5)) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  const auto waited = std::chrono::steady_clock::now() - t0;
  runner.stop();
  EXPECT_GT(m.snapshots().latest_version(), before);
  // A minimum-gap cap would have held it until 2 s after the first composition.
  EXPECT_LT(waited, std::chrono::milliseconds(1500));
  EXPECT_EQ(m.acquire()->costs().at({20, 20}), core::kLethalCost);
}

// A writer flooding the costmap cannot make the thread compose faster than the cap (plus the
// burst): counted over a measured stretch, so a slow machine only lowers the count.
TEST(CostmapThreads, RunnerHoldsAFloodOfInputsToTheRateCap) {
  const core::GridGeometry g{50, 50, 0.1, {}};
  LayeredCostmap m({g, false, "me"});
  auto& fleet = m.add_layer<FleetLayer>(0.2, 5.0, 1e9);
  core::SteadyClock clock;
  constexpr double kCapHz = 20.0;
  CostmapRunner runner(m, clock, kCapHz, 0.1);
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    for (long long k = 2; !stop.load(std::memory_order_relaxed); ++k) {
      (void)fleet.set_robot_pose({RobotId::from("b"), pose_for(k), 0.23, clock.now()});
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
  });
  const auto t0 = std::chrono::steady_clock::now();
  runner.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const std::uint64_t n = runner.compositions();
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  stop = true;
  writer.join();
  runner.stop();
  EXPECT_LE(static_cast<double>(n), elapsed_s * kCapHz + CostmapRunner::kBurst + 1) << n;
  EXPECT_GE(n, 3U) << "the flood was composed at all";
}

}  // namespace
}  // namespace amr::costmap
