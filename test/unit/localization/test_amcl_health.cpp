// The filter's own judgement: particles cannot stand in walls or unknown space, and the health
// signal (covariance, explained beams, "uncertain") follows what the filter knows.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "amr/core/angles.hpp"
#include "amr/localization/amcl.hpp"
#include "sim_fixture.hpp"

namespace amr::localization {
namespace {

using testing::Lidar;
using testing::make_scan_template;
using testing::make_test_map;

bool stands_free(const OccupancyGrid& map, const core::Pose2& p) {
  const auto v = map.value_at(p.position());
  return v.has_value() && is_free(*v);
}

TEST(AmclFreeSpace, ARecoveryRotationBesideAWallKeepsEveryParticleOutOfIt) {
  // The robot turns on the spot 0.35 m from the left wall's notch (solid for 1.4 m), with a
  // wide initial cloud: a third of it starts inside the wall. nav2 scores those particles'
  // beams as perfect hits and the estimate can end up in the wall.
  const OccupancyGrid map = make_test_map();
  config::AmclConfig c;
  c.update_min_a = 0.1;
  Amcl amcl(c, map, 5);
  const core::Pose2 truth{0.75, 6.5, 0.0};
  ASSERT_TRUE(stands_free(map, truth));
  ASSERT_FALSE(stands_free(map, {0.3, 6.5, 0.0}));  // the notch
  const Eigen::Matrix3d cov = Eigen::Vector3d(0.3 * 0.3, 0.3 * 0.3, 0.2 * 0.2).asDiagonal();
  ASSERT_TRUE(amcl.set_initial_pose(truth, cov).ok());
  int in_wall = 0;
  for (const Particle& p : amcl.particles()) {
    in_wall += stands_free(map, p.pose) ? 0 : 1;
  }
  ASSERT_GT(in_wall, 150);  // the test starts with particles in the wall

  Lidar lidar(map, 6);
  LaserScan scan = make_scan_template();
  for (int step = 0; step <= 40; ++step) {  // a full turn in 0.16 rad steps
    const core::Pose2 now{truth.x, truth.y, core::normalize_angle(0.16 * step)};
    lidar.measure(now, scan);
    const UpdateResult r = amcl.update({0.0, 0.0, 0.16 * step}, scan);
    if (!r.updated()) {
      continue;
    }
    double weight_in_wall = 0.0;
    double total = 0.0;
    for (const Particle& p : amcl.particles()) {
      total += p.weight;
      weight_in_wall += stands_free(map, p.pose) ? 0.0 : p.weight;
    }
    // Before resampling every particle in the wall had weight 0; resampling drew none of them.
    EXPECT_EQ(weight_in_wall, 0.0) << "step " << step;
    EXPECT_NEAR(total, 1.0, 1e-9);
    EXPECT_TRUE(stands_free(map, amcl.estimate().pose)) << "step " << step;
  }
  EXPECT_LT(core::distance(amcl.estimate().pose.position(), truth.position()), 0.05);
}

class AmclHealth : public ::testing::Test {
 protected:
  AmclHealth() : map_(make_test_map()), scan_(make_scan_template()), lidar_(map_, 8) {}

  /// Updates at `truth` with odometry `odom` (a fresh pose each call passes update_min_d).
  UpdateResult step(Amcl& amcl, const core::Pose2& truth, const core::Pose2& odom) {
    lidar_.measure(truth, scan_);
    return amcl.update(odom, scan_);
  }

  OccupancyGrid map_;
  LaserScan scan_;
  Lidar lidar_;
};

TEST_F(AmclHealth, AConfidentStartIsNotUncertainAndTrackingKeepsItSo) {
  Amcl amcl(config::AmclConfig{}, map_, 9);
  const core::Pose2 start{2.0, 3.0, 0.0};
  ASSERT_TRUE(amcl.set_initial_pose(start, Eigen::Matrix3d::Identity() * 0.01).ok());
  EXPECT_FALSE(amcl.health().uncertain);  // 0.1 m / 0.1 rad: within the thresholds
  EXPECT_EQ(amcl.health().sensor_updates, 0U);
  for (int i = 0; i < 10; ++i) {
    const core::Pose2 p{2.0 + 0.3 * i, 3.0, 0.0};
    ASSERT_TRUE(step(amcl, p, {0.3 * i, 0.0, 0.0}).updated());
    const LocalizationHealth& h = amcl.health();
    EXPECT_FALSE(h.uncertain) << i;
    EXPECT_GT(h.explained_fraction, 0.9) << i;
    EXPECT_GT(h.beams_weighed, 50U);
    EXPECT_LT(std::sqrt(h.cov_xx), 0.1);
    EXPECT_EQ(h.beams_excluded_fleet, 0U);
  }
  EXPECT_EQ(amcl.health().sensor_updates, 10U);
}

TEST_F(AmclHealth, AGlobalLocalizationIsUncertainUntilItConverges) {
  config::AmclConfig c;
  c.max_particles = 10000;
  c.recovery_alpha_slow = 0.001;
  c.recovery_alpha_fast = 0.1;
  Amcl amcl(c, map_, 10);
  ASSERT_TRUE(amcl.global_localization().ok());
  EXPECT_TRUE(amcl.health().uncertain);
  const auto route = testing::make_route();
  int first_certain = -1;
  for (std::size_t i = 0; i < 400; i += 6) {
    if (!step(amcl, route[i], route[i]).updated()) {
      continue;
    }
    if (std::getenv("AMCL_TRACE") != nullptr) {
      const LocalizationHealth& h = amcl.health();
      std::printf("  %zu: err %.3f std %.3f %.3f %.3f explained %.2f cluster %.2f n %d %s\n", i,
                  core::distance(amcl.estimate().pose.position(), route[i].position()),
                  std::sqrt(h.cov_xx), std::sqrt(h.cov_yy), std::sqrt(h.cov_yaw),
                  h.explained_fraction, h.cluster_weight, amcl.estimate().particle_count,
                  h.uncertain ? "UNCERTAIN" : "");
    }
    if (!amcl.health().uncertain && first_certain < 0) {
      first_certain = static_cast<int>(i);
      // Certain only once it is right.
      EXPECT_LT(core::distance(amcl.estimate().pose.position(), route[i].position()), 0.1);
    }
  }
  EXPECT_GT(first_certain, 0);
  EXPECT_FALSE(amcl.health().uncertain);
}

TEST_F(AmclHealth, ScansTheMapDoesNotExplainMakeItUncertainAndItClearsSlowly) {
  config::AmclConfig c;
  c.health_clear_updates = 3;
  Amcl amcl(c, map_, 11);
  const core::Pose2 start{2.0, 3.0, 0.0};
  ASSERT_TRUE(amcl.set_initial_pose(start, Eigen::Matrix3d::Identity() * 0.001).ok());
  ASSERT_TRUE(step(amcl, start, {0, 0, 0}).updated());
  ASSERT_FALSE(amcl.health().uncertain);
  // The robot is carried off (odometry says it barely moved): its scans come from elsewhere.
  const core::Pose2 elsewhere{14.0, 8.0, 2.0};
  ASSERT_TRUE(step(amcl, elsewhere, {0.3, 0.0, 0.0}).updated());
  EXPECT_LT(amcl.health().explained_fraction, 0.5);
  EXPECT_TRUE(amcl.health().uncertain);

  // Put back where the filter believes it is: good again, but "uncertain" holds for
  // health_clear_updates - 1 more good updates.
  const core::Pose2 back = amcl.estimate().pose;
  std::vector<bool> flags;
  for (int i = 1; i <= 4; ++i) {
    ASSERT_TRUE(step(amcl, {back.x + 0.3 * i, back.y, back.yaw},
                     core::compose({0.3, 0.0, 0.0},
                                   core::relative(back, {back.x + 0.3 * i, back.y, back.yaw})))
                    .updated());
    flags.push_back(amcl.health().uncertain);
  }
  EXPECT_GT(amcl.health().explained_fraction, 0.9);
  EXPECT_EQ(flags, (std::vector<bool>{true, true, false, false}));
}

TEST_F(AmclHealth, ThresholdsComeFromTheConfig) {
  // The same mildly spread cloud: uncertain with a tight position threshold, not with the
  // default one.
  const core::Pose2 start{2.0, 3.0, 0.0};
  const Eigen::Matrix3d cov = Eigen::Vector3d(0.08 * 0.08, 0.08 * 0.08, 0.02 * 0.02).asDiagonal();
  config::AmclConfig tight;
  tight.health_max_std_xy = 0.02;
  Amcl a(tight, map_, 12);
  Amcl b(config::AmclConfig{}, map_, 12);
  ASSERT_TRUE(a.set_initial_pose(start, cov).ok());
  ASSERT_TRUE(b.set_initial_pose(start, cov).ok());
  EXPECT_TRUE(a.health().uncertain);
  EXPECT_FALSE(b.health().uncertain);
  EXPECT_NEAR(std::sqrt(b.health().cov_xx), 0.08, 0.01);
  EXPECT_NEAR(std::sqrt(b.health().cov_yaw), 0.02, 0.005);
}

TEST_F(AmclHealth, FleetExcludedBeamsAreCountedAndNotWeighed) {
  const core::Pose2 start{2.0, 3.0, 0.0};
  Amcl aware(config::AmclConfig{}, map_, 13);
  Amcl blind(config::AmclConfig{}, map_, 13);
  ASSERT_TRUE(aware.set_initial_pose(start, Eigen::Matrix3d::Identity() * 0.001).ok());
  ASSERT_TRUE(blind.set_initial_pose(start, Eigen::Matrix3d::Identity() * 0.001).ok());
  lidar_.measure(start, scan_);
  // Below and above the robot (straight ahead the beams are max-range: not weighed anyway).
  const std::vector<RobotDisc> others{{{2.2, 1.8}, 0.3}, {{2.0, 4.2}, 0.3}};
  ASSERT_TRUE(aware.update({0, 0, 0}, scan_, others).updated());
  ASSERT_TRUE(blind.update({0, 0, 0}, scan_).updated());
  const LocalizationHealth& h = aware.health();
  // The discs (0.4 m with the margin) 1.2 m from the sensor cover about 38 degrees each:
  // 6-7 of the 60 beams (6 degrees apart) each.
  EXPECT_GE(h.beams_excluded_fleet, 11U);
  EXPECT_LE(h.beams_excluded_fleet, 15U);
  EXPECT_EQ(blind.health().beams_excluded_fleet, 0U);
  EXPECT_EQ(h.beams_weighed + h.beams_excluded_fleet, blind.health().beams_weighed);
}

}  // namespace
}  // namespace amr::localization
