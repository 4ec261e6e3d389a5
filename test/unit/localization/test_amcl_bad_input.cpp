// Failure paths: bad scans, bad odometry, bad initial poses and configs never corrupt what the
// filter already knows.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "amr/core/angles.hpp"
#include "amr/localization/amcl.hpp"
#include "sim_fixture.hpp"

namespace amr::localization {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

config::AmclConfig product_config() {
  config::AmclConfig c;
  c.laser_model_type = "likelihood_field_prob";
  return c;
}

bool same_particles(std::span<const Particle> a, std::span<const Particle> b) {
  if (a.size() != b.size()) {
    return false;
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!(a[i].pose == b[i].pose) || a[i].weight != b[i].weight) {
      return false;
    }
  }
  return true;
}

class AmclBadInput : public ::testing::Test {
 protected:
  AmclBadInput()
      : map_(testing::make_test_map()),
        route_(testing::make_route()),
        scan_(testing::make_scan_template()),
        lidar_(map_, 3),
        odom_({0.0, 0.0, 0.0}, 4),
        amcl_(product_config(), map_, 5) {
    const Eigen::Matrix3d cov = Eigen::Vector3d(0.01, 0.01, 0.003).asDiagonal();
    EXPECT_TRUE(amcl_.set_initial_pose(route_.front(), cov).ok());
  }

  /// Drives route[from, to) with scans mangled by `mangle`; returns the worst error seen at
  /// filter updates.
  template <class Mangle>
  double drive(std::size_t from, std::size_t to, Mangle&& mangle) {
    double worst = 0.0;
    for (std::size_t i = from; i < to; ++i) {
      if (i > from) {
        odom_.step(route_[i - 1], route_[i]);
      }
      lidar_.measure(route_[i], scan_);
      mangle(i, scan_);
      if (amcl_.update(odom_.pose(), scan_).updated()) {
        worst =
            std::max(worst, core::distance(amcl_.estimate().pose.position(), route_[i].position()));
        EXPECT_TRUE(core::is_finite(amcl_.estimate().pose));
        EXPECT_TRUE(amcl_.estimate().covariance.allFinite());
      }
      last_ = i;
    }
    return worst;
  }

  /// Moves the robot `n` route steps (0.05 m each) without calling update().
  std::size_t advance(std::size_t n) {
    for (std::size_t i = last_ + 1; i <= last_ + n; ++i) {
      odom_.step(route_[i - 1], route_[i]);
    }
    last_ += n;
    return last_;
  }

  OccupancyGrid map_;
  std::vector<core::Pose2> route_;
  LaserScan scan_;
  testing::Lidar lidar_;
  testing::Odometry odom_;
  Amcl amcl_;
  std::size_t last_ = 0;
};

TEST_F(AmclBadInput, NanAndInfRangesAreSkippedAndTrackingHolds) {
  const double worst = drive(0, 200, [](std::size_t i, LaserScan& s) {
    for (std::size_t k = 0; k < s.ranges.size(); ++k) {
      switch ((k + i) % 5) {
        case 0:
          s.ranges[k] = kNan;
          break;
        case 1:
          s.ranges[k] = kInf;
          break;
        case 2:
          s.ranges[k] = -kInf;
          break;
        case 3:
          s.ranges[k] = 1e9;  // beyond range_max
          break;
        default:
          break;  // every fifth beam is real
      }
    }
  });
  EXPECT_LT(worst, 0.1);
}

TEST_F(AmclBadInput, EmptyAndAllInvalidScansMoveWithOdometryButDoNotReweigh) {
  drive(0, 20, [](std::size_t, LaserScan&) {});
  LaserScan empty = scan_;
  empty.ranges.clear();
  // Move far enough to pass update_min_d, then offer scans without a usable beam.
  advance(7);
  const std::vector<Particle> before(amcl_.particles().begin(), amcl_.particles().end());
  const UpdateResult r = amcl_.update(odom_.pose(), empty);
  EXPECT_EQ(r.status, UpdateStatus::no_valid_beams);
  EXPECT_FALSE(r.updated());
  // Weights unchanged (no sensor update, no resampling), poses moved by odometry.
  ASSERT_EQ(amcl_.particles().size(), before.size());
  EXPECT_EQ(amcl_.particles()[0].weight, before[0].weight);
  EXPECT_GT(core::distance(amcl_.particles()[0].pose.position(), before[0].pose.position()), 0.05);
  advance(7);
  LaserScan all_nan = scan_;
  all_nan.ranges.assign(all_nan.ranges.size(), kNan);
  EXPECT_EQ(amcl_.update(odom_.pose(), all_nan).status, UpdateStatus::no_valid_beams);
  // A good scan afterwards updates again and the estimate is still right.
  const std::size_t at = advance(7);
  lidar_.measure(route_[at], scan_);
  EXPECT_TRUE(amcl_.update(odom_.pose(), scan_).updated());
  EXPECT_LT(core::distance(amcl_.estimate().pose.position(), route_[at].position()), 0.1);
}

TEST_F(AmclBadInput, BrokenScanGeometryAndNanOdometryAreRejectedWithoutATrace) {
  drive(0, 20, [](std::size_t, LaserScan&) {});
  const std::vector<Particle> before(amcl_.particles().begin(), amcl_.particles().end());
  const PoseEstimate estimate = amcl_.estimate();
  const std::size_t at = advance(7);
  LaserScan bad = scan_;
  bad.angle_increment = kNan;
  EXPECT_EQ(amcl_.update(odom_.pose(), bad).status, UpdateStatus::rejected_scan);
  bad = scan_;
  bad.range_max = -1.0;
  EXPECT_EQ(amcl_.update(odom_.pose(), bad).status, UpdateStatus::rejected_scan);
  bad = scan_;
  bad.sensor_pose.yaw = kInf;
  EXPECT_EQ(amcl_.update(odom_.pose(), bad).status, UpdateStatus::rejected_scan);
  EXPECT_EQ(amcl_.update({kNan, 0.0, 0.0}, scan_).status, UpdateStatus::rejected_odometry);
  EXPECT_EQ(amcl_.update({0.0, 0.0, kInf}, scan_).status, UpdateStatus::rejected_odometry);
  EXPECT_TRUE(same_particles(amcl_.particles(), before));
  EXPECT_EQ(amcl_.estimate().pose, estimate.pose);
  // The motion since the last good update is still applied by the next good one.
  lidar_.measure(route_[at], scan_);
  EXPECT_TRUE(amcl_.update(odom_.pose(), scan_).updated());
  EXPECT_LT(core::distance(amcl_.estimate().pose.position(), route_[at].position()), 0.1);
}

TEST_F(AmclBadInput, AnOdometryResetIsNotMistakenForMotion) {
  const std::size_t half = route_.size() / 3;
  EXPECT_LT(drive(0, half, [](std::size_t, LaserScan&) {}), 0.1);
  // The wheel driver restarts: odometry jumps to (0, 0, 0) and carries on from there.
  odom_.reset({-7.0, 4.0, 2.5});
  lidar_.measure(route_[half], scan_);
  const UpdateResult r = amcl_.update(odom_.pose(), scan_);
  EXPECT_EQ(r.status, UpdateStatus::odometry_jump);
  EXPECT_TRUE(r.updated());
  EXPECT_LT(core::distance(amcl_.estimate().pose.position(), route_[half].position()), 0.1);
  last_ = half;
  EXPECT_LT(drive(half, 2 * half, [](std::size_t, LaserScan&) {}), 0.1);
}

TEST_F(AmclBadInput, NotInitializedFilterRefusesUpdates) {
  Amcl fresh(product_config(), map_);
  lidar_.measure(route_.front(), scan_);
  EXPECT_EQ(fresh.update({0, 0, 0}, scan_).status, UpdateStatus::not_initialized);
  EXPECT_FALSE(fresh.estimate().valid);
  EXPECT_TRUE(fresh.particles().empty());
}

TEST_F(AmclBadInput, BadInitialPosesAreRefusedAndTheFilterKeepsItsState) {
  const std::vector<Particle> before(amcl_.particles().begin(), amcl_.particles().end());
  const Eigen::Matrix3d good = Eigen::Matrix3d::Identity() * 0.01;
  EXPECT_FALSE(amcl_.set_initial_pose({kNan, 0.0, 0.0}, good).ok());
  Eigen::Matrix3d asymmetric = good;
  asymmetric(0, 1) = 0.005;
  EXPECT_FALSE(amcl_.set_initial_pose({1.0, 1.0, 0.0}, asymmetric).ok());
  Eigen::Matrix3d negative = good;
  negative(2, 2) = -0.5;
  const core::Status s = amcl_.set_initial_pose({1.0, 1.0, 0.0}, negative);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("positive semi-definite"), std::string::npos);
  Eigen::Matrix3d nan_cov = good;
  nan_cov(1, 1) = kNan;
  EXPECT_FALSE(amcl_.set_initial_pose({1.0, 1.0, 0.0}, nan_cov).ok());
  EXPECT_TRUE(same_particles(amcl_.particles(), before));
  // A singular (zero) covariance is fine: every particle on the pose.
  EXPECT_TRUE(amcl_.set_initial_pose({2.0, 3.0, 0.5}, Eigen::Matrix3d::Zero()).ok());
  EXPECT_NEAR(amcl_.estimate().pose.x, 2.0, 1e-12);
  EXPECT_NEAR(amcl_.estimate().covariance.norm(), 0.0, 1e-12);
}

TEST(AmclConstruction, UnusableConfigsAndMapsThrowAtStartUp) {
  const OccupancyGrid map = testing::make_test_map();
  config::AmclConfig c;
  c.min_particles = 3000;
  EXPECT_THROW(Amcl(c, map), std::invalid_argument);
  c = {};
  c.laser_model_type = "sonar";
  EXPECT_THROW(Amcl(c, map), std::invalid_argument);
  EXPECT_THROW(Amcl(config::AmclConfig{}, OccupancyGrid{}), std::invalid_argument);
  // A map without a free cell: tracking works, global localization says why it cannot.
  Amcl blocked(config::AmclConfig{}, OccupancyGrid(map.geometry(), core::kLethalCost));
  const core::Status s = blocked.global_localization();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("no free cell"), std::string::npos);
}

}  // namespace
}  // namespace amr::localization
