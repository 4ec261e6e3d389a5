// update(), set_initial_pose() and global_localization() allocate nothing after
// construction: every operator new and every malloc/calloc/realloc made on this thread while a
// measurement is armed is counted (amr_test_alloc_counter; malloc & co. are wrapped at link
// time with -Wl,--wrap, which catches direct calls from the static libraries too).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <limits>

#include "amr/localization/amcl.hpp"
#include "amr/test_support/alloc_counter.hpp"
#include "sim_fixture.hpp"

namespace amr::localization {
namespace {

using Armed = test_support::AllocationCounter;

// Volatile sinks: an optimizer may drop a new/delete pair nobody can observe (C++14
// allocation elision), and the counter's self-test would then see nothing.
std::vector<int>* volatile g_vector_sink = nullptr;
void* volatile g_malloc_sink = nullptr;

TEST(AllocationCounter, SeesAllocations) {
  Armed armed;
  g_vector_sink = new std::vector<int>(100);
  g_malloc_sink = std::malloc(64);
  const std::uint64_t counted = armed.count();
  std::free(g_malloc_sink);
  delete g_vector_sink;
  EXPECT_GE(counted, 3U);  // the vector object, its buffer and the malloc
}

/// Eight other robots around the route's pose at step i: two ahead, two behind, four beside.
std::vector<RobotDisc> fleet_around(const core::Pose2& p) {
  std::vector<RobotDisc> out;
  for (const core::Pose2 offset :
       {core::Pose2{1.2, 0.0, 0.0}, core::Pose2{2.4, 0.2, 0.0}, core::Pose2{-1.2, 0.0, 0.0},
        core::Pose2{-2.4, -0.2, 0.0}, core::Pose2{0.0, 1.0, 0.0}, core::Pose2{0.0, -1.0, 0.0},
        core::Pose2{1.5, 1.2, 0.0}, core::Pose2{-1.5, -1.2, 0.0}}) {
    out.push_back({core::compose(p, offset).position(), 0.35});
  }
  return out;
}

void run_filter_without_allocating(const char* model, int max_particles, std::size_t steps,
                                   bool fleet = false) {
  const OccupancyGrid map = testing::make_test_map();
  std::vector<core::Pose2> route = testing::make_route();
  route.resize(std::min(route.size(), steps));
  config::AmclConfig c;
  c.laser_model_type = model;
  c.max_particles = max_particles;
  c.min_particles = 100;
  c.recovery_alpha_slow = 0.001;  // exercise random injection too
  c.recovery_alpha_fast = 0.1;
  Amcl amcl(c, map, 9);
  testing::Lidar lidar(map, 10);
  testing::Odometry odom({0, 0, 0}, 11);
  // Scans prepared up front: the test's own buffers must not count.
  std::vector<LaserScan> scans(route.size(), testing::make_scan_template());
  std::vector<core::Pose2> odoms(route.size());
  std::vector<std::vector<RobotDisc>> others(route.size());
  for (std::size_t i = 0; i < route.size(); ++i) {
    if (fleet) {
      others[i] = fleet_around(route[i]);
    }
    if (i > 0) {
      odom.step(route[i - 1], route[i]);
    }
    lidar.measure(route[i], scans[i]);
    odoms[i] = odom.pose();
  }
  LaserScan empty = testing::make_scan_template();
  LaserScan nan_scan = scans[0];
  nan_scan.ranges.assign(nan_scan.ranges.size(), std::numeric_limits<double>::quiet_NaN());
  const Eigen::Matrix3d cov = Eigen::Vector3d(0.25, 0.25, 0.07).asDiagonal();

  int updated = 0;
  std::size_t excluded = 0;
  std::uint64_t allocations = 0;
  {
    Armed armed;
    ASSERT_TRUE(amcl.global_localization().ok());
    ASSERT_TRUE(amcl.set_initial_pose(route.front(), cov).ok());
    for (std::size_t i = 0; i < route.size(); ++i) {
      updated += amcl.update(odoms[i], scans[i], others[i]).updated() ? 1 : 0;
      excluded += amcl.health().beams_excluded_fleet;
      if (i % 50 == 25) {
        (void)amcl.update(odoms[i], empty);
        (void)amcl.update(odoms[i], nan_scan);
        (void)amcl.update({odoms[i].x + 10.0, odoms[i].y, odoms[i].yaw}, scans[i]);  // a jump
        (void)amcl.update(odoms[i], scans[i]);
      }
    }
    (void)amcl.estimate();
    (void)amcl.health();
    allocations = armed.count();
  }
  EXPECT_GT(updated, static_cast<int>(route.size() / 6));
  EXPECT_EQ(allocations, 0U) << model;
  EXPECT_EQ(excluded > 0, fleet) << model;  // the fleet-aware path really ran
}

TEST(AmclNoAllocation, LikelihoodFieldUpdatesAllocateNothing) {
  run_filter_without_allocating("likelihood_field", 2000, 700);
}

TEST(AmclNoAllocation, ProductAndBeamModelsAllocateNothing) {
  run_filter_without_allocating("likelihood_field_prob", 2000, 300);  // beam skipping on
  run_filter_without_allocating("beam", 200, 100);
}

TEST(AmclNoAllocation, FleetAwareUpdatesWithEightRobotsAllocateNothing) {
  run_filter_without_allocating("likelihood_field_prob", 2000, 300, true);
  run_filter_without_allocating("likelihood_field", 2000, 200, true);
  run_filter_without_allocating("beam", 200, 50, true);
}

}  // namespace
}  // namespace amr::localization
