// Filter mechanics: gating, the resampling interval, global localization's sampling.

#include <gtest/gtest.h>

#include "amr/localization/amcl.hpp"
#include "sim_fixture.hpp"

namespace amr::localization {
namespace {

class AmclFilter : public ::testing::Test {
 protected:
  AmclFilter() : map_(testing::make_test_map()), scan_(testing::make_scan_template()) {
    testing::Lidar lidar(map_, 1);
    lidar.measure(start_, scan_);
  }
  OccupancyGrid map_;
  LaserScan scan_;
  core::Pose2 start_{2.0, 3.0, 0.0};
};

TEST_F(AmclFilter, UpdatesOnlyAfterMovingUpdateMinDOrTurningUpdateMinA) {
  config::AmclConfig c;  // update_min_d 0.25 m, update_min_a 0.2 rad
  Amcl amcl(c, map_, 2);
  ASSERT_TRUE(amcl.set_initial_pose(start_, Eigen::Matrix3d::Identity() * 1e-4).ok());
  EXPECT_EQ(amcl.update({0, 0, 0}, scan_).status, UpdateStatus::updated);  // first scan
  EXPECT_EQ(amcl.update({0.1, 0, 0}, scan_).status, UpdateStatus::skipped);
  EXPECT_EQ(amcl.update({0.2, 0.1, 0.1}, scan_).status, UpdateStatus::skipped);
  EXPECT_EQ(amcl.update({0.2, 0.2, 0.1}, scan_).status, UpdateStatus::updated);  // 0.28 m
  EXPECT_EQ(amcl.update({0.2, 0.2, 0.25}, scan_).status, UpdateStatus::skipped);
  EXPECT_EQ(amcl.update({0.2, 0.2, 0.31}, scan_).status, UpdateStatus::updated);  // 0.21 rad
}

TEST_F(AmclFilter, ResamplesEveryResampleIntervalUpdates) {
  config::AmclConfig c;
  c.resample_interval = 3;
  c.update_min_d = 0.0;
  c.update_min_a = 0.0;
  Amcl amcl(c, map_, 3);
  const Eigen::Matrix3d cov = Eigen::Vector3d(0.04, 0.04, 0.01).asDiagonal();
  ASSERT_TRUE(amcl.set_initial_pose(start_, cov).ok());
  const auto uniform = [&] {
    const double w = amcl.particles()[0].weight;
    for (const Particle& p : amcl.particles()) {
      if (p.weight != w) {
        return false;
      }
    }
    return true;
  };
  double x = 0.0;
  for (int update = 1; update <= 6; ++update) {
    x += 1e-3;
    ASSERT_TRUE(amcl.update({x, 0, 0}, scan_).updated());
    EXPECT_EQ(uniform(), update % 3 == 0) << update;
    double total = 0.0;
    for (const Particle& p : amcl.particles()) {
      total += p.weight;
    }
    EXPECT_NEAR(total, 1.0, 1e-9);
  }
}

TEST_F(AmclFilter, GlobalLocalizationSamplesFreeCellsOnlyWithEveryHeading) {
  config::AmclConfig c;
  Amcl amcl(c, map_, 4);
  ASSERT_TRUE(amcl.global_localization().ok());
  ASSERT_EQ(amcl.particles().size(), 2000U);
  int quadrants[4] = {0, 0, 0, 0};
  for (const Particle& p : amcl.particles()) {
    const auto v = map_.value_at(p.pose.position());
    ASSERT_TRUE(v.has_value());
    EXPECT_TRUE(is_free(*v));
    ++quadrants[static_cast<int>((p.pose.yaw + core::kPi) / (core::kPi / 2)) % 4];
  }
  for (const int q : quadrants) {
    EXPECT_GT(q, 400);
  }
  EXPECT_GT(amcl.estimate().cluster_count, 10);
  EXPECT_TRUE(amcl.estimate().valid);
}

}  // namespace
}  // namespace amr::localization
