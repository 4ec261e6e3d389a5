// update(), set_initial_pose() and global_localization() allocate nothing after
// construction: every operator new and every malloc/calloc/realloc made from our code while a
// measurement is armed is counted. operator new is replaced below; malloc & co. are wrapped at
// link time (-Wl,--wrap), which catches direct calls from the static libraries too.

#include <gtest/gtest.h>

// The replacements below pair operator new with malloc and operator delete with free; GCC's
// -Wmismatched-new-delete sees through the inlined replacement and flags that pairing.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <limits>
#include <new>

#include "amr/localization/amcl.hpp"
#include "sim_fixture.hpp"

namespace {
std::atomic<bool> g_armed{false};
std::atomic<long> g_allocations{0};

void note_allocation() {
  if (g_armed.load(std::memory_order_relaxed)) {
    g_allocations.fetch_add(1, std::memory_order_relaxed);
  }
}
}  // namespace

extern "C" {
void* __real_malloc(std::size_t size);                 // NOLINT(readability-identifier-naming)
void* __real_calloc(std::size_t n, std::size_t size);  // NOLINT(readability-identifier-naming)
void* __real_realloc(void* p, std::size_t size);       // NOLINT(readability-identifier-naming)
void* __wrap_malloc(std::size_t size) {                // NOLINT(readability-identifier-naming)
  note_allocation();
  return __real_malloc(size);
}
void* __wrap_calloc(std::size_t n, std::size_t size) {  // NOLINT(readability-identifier-naming)
  note_allocation();
  return __real_calloc(n, size);
}
void* __wrap_realloc(void* p, std::size_t size) {  // NOLINT(readability-identifier-naming)
  note_allocation();
  return __real_realloc(p, size);
}
}

void* operator new(std::size_t size) {
  note_allocation();
  if (void* p = std::malloc(size == 0 ? 1 : size)) {
    return p;
  }
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return operator new(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  note_allocation();
  return std::malloc(size == 0 ? 1 : size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return operator new(size, std::nothrow);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace amr::localization {
namespace {

class Armed {
 public:
  Armed() {
    g_allocations = 0;
    g_armed = true;
  }
  Armed(const Armed&) = delete;
  Armed& operator=(const Armed&) = delete;
  ~Armed() { g_armed = false; }
  long count() const { return g_allocations.load(); }
};

TEST(AllocationCounter, SeesAllocations) {
  Armed armed;
  auto* v = new std::vector<int>(100);
  void* m = std::malloc(64);
  const long counted = armed.count();
  std::free(m);
  delete v;
  EXPECT_GE(counted, 3);  // the vector object, its buffer and the malloc
}

void run_filter_without_allocating(const char* model, int max_particles, std::size_t steps) {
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
  for (std::size_t i = 0; i < route.size(); ++i) {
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
  long allocations = 0;
  {
    Armed armed;
    ASSERT_TRUE(amcl.global_localization().ok());
    ASSERT_TRUE(amcl.set_initial_pose(route.front(), cov).ok());
    for (std::size_t i = 0; i < route.size(); ++i) {
      updated += amcl.update(odoms[i], scans[i]).updated() ? 1 : 0;
      if (i % 50 == 25) {
        (void)amcl.update(odoms[i], empty);
        (void)amcl.update(odoms[i], nan_scan);
        (void)amcl.update({odoms[i].x + 10.0, odoms[i].y, odoms[i].yaw}, scans[i]);  // a jump
        (void)amcl.update(odoms[i], scans[i]);
      }
    }
    (void)amcl.estimate();
    allocations = armed.count();
  }
  EXPECT_GT(updated, static_cast<int>(route.size() / 6));
  EXPECT_EQ(allocations, 0) << model;
}

TEST(AmclNoAllocation, LikelihoodFieldUpdatesAllocateNothing) {
  run_filter_without_allocating("likelihood_field", 2000, 700);
}

TEST(AmclNoAllocation, ProductAndBeamModelsAllocateNothing) {
  run_filter_without_allocating("likelihood_field_prob", 2000, 300);
  run_filter_without_allocating("beam", 200, 100);
}

}  // namespace
}  // namespace amr::localization
