#include "amr/control/odometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "amr/core/angles.hpp"

namespace amr::control {
namespace {

config::WheelsConfig wheels() {
  config::WheelsConfig c;
  c.radius_m = 0.08;
  c.track_width_m = 0.45;
  c.gear_ratio = 20.0;
  c.encoder_counts_per_rev = 4096;
  c.left_inverted = false;
  c.right_inverted = true;
  return c;
}

// Drives the odometry with exact encoder counts for a constant twist over `seconds`, sampled
// at `rate_hz`, the way the control loop reads them at each SYNC (counts are integers).
core::Pose2 drive(Odometry& odom, const DiffDrive& dd, core::Twist2 twist, double seconds,
                  double rate_hz, std::int32_t start_counts = 0) {
  const auto w = dd.to_wheels(twist);
  const double counts_per_wheel_rad =
      dd.config().encoder_counts_per_rev * dd.config().gear_ratio / (2.0 * M_PI);
  const int steps = static_cast<int>(std::lround(seconds * rate_hz));
  odom.reset({}, start_counts, start_counts);
  for (int i = 1; i <= steps; ++i) {
    const double t = i / rate_hz;
    // Right module is mirror-mounted: its counter runs backwards for forward motion.
    const auto left =
        static_cast<std::int64_t>(std::llround(w.left_rad_s * t * counts_per_wheel_rad));
    const auto right =
        static_cast<std::int64_t>(std::llround(-w.right_rad_s * t * counts_per_wheel_rad));
    odom.update(static_cast<std::int32_t>(static_cast<std::uint32_t>(start_counts + left)),
                static_cast<std::int32_t>(static_cast<std::uint32_t>(start_counts + right)),
                1.0 / rate_hz);
  }
  return odom.state().pose;
}

TEST(Odometry, StraightLineOfTenMetres) {
  const DiffDrive dd(wheels());
  Odometry odom(dd);
  const auto pose = drive(odom, dd, {0.5, 0.0}, 20.0, 100.0);
  EXPECT_NEAR(pose.x, 10.0, 1e-3);
  EXPECT_NEAR(pose.y, 0.0, 1e-3);
  EXPECT_NEAR(core::rad_to_deg(pose.yaw), 0.0, 0.1);
  EXPECT_NEAR(odom.state().velocity.v, 0.5, 1e-3);
}

TEST(Odometry, FullCircleClosesWithinAMillimetre) {
  const DiffDrive dd(wheels());
  Odometry odom(dd);
  // Radius 1.59 m: circumference 10 m, at 0.5 m/s -> 20 s.
  const double radius = 10.0 / (2.0 * M_PI);
  const double v = 0.5;
  const auto pose = drive(odom, dd, {v, v / radius}, 20.0, 100.0);
  EXPECT_NEAR(pose.x, 0.0, 1e-3);
  EXPECT_NEAR(pose.y, 0.0, 1e-3);
  EXPECT_NEAR(core::rad_to_deg(pose.yaw), 0.0, 0.1);
  // Half-way the robot is at (0, 2r) facing backwards.
  Odometry half(dd);
  const auto mid = drive(half, dd, {v, v / radius}, 10.0, 100.0);
  EXPECT_NEAR(mid.x, 0.0, 1e-3);
  EXPECT_NEAR(mid.y, 2.0 * radius, 1e-3);
  EXPECT_NEAR(std::abs(core::rad_to_deg(mid.yaw)), 180.0, 0.1);
}

TEST(Odometry, ArcIsExactAtAnySampleRate) {
  const DiffDrive dd(wheels());
  Odometry coarse(dd);
  Odometry fine(dd);
  const core::Twist2 twist{0.4, 0.3};
  const auto a = drive(coarse, dd, twist, 10.0, 5.0);
  const auto b = drive(fine, dd, twist, 10.0, 1000.0);
  EXPECT_NEAR(a.x, b.x, 1e-3);
  EXPECT_NEAR(a.y, b.y, 1e-3);
  EXPECT_NEAR(core::shortest_angular_distance(a.yaw, b.yaw), 0.0, core::deg_to_rad(0.1));
}

TEST(Odometry, TurnInPlace) {
  const DiffDrive dd(wheels());
  Odometry odom(dd);
  const auto pose = drive(odom, dd, {0.0, 1.0}, M_PI, 100.0);  // half a turn
  EXPECT_NEAR(pose.x, 0.0, 1e-3);
  EXPECT_NEAR(pose.y, 0.0, 1e-3);
  EXPECT_NEAR(std::abs(core::rad_to_deg(pose.yaw)), 180.0, 0.1);
}

TEST(Odometry, EncoderWrapAroundIsInvisible) {
  const DiffDrive dd(wheels());
  Odometry wrapped(dd);
  Odometry plain(dd);
  // Start 1000 counts below the int32 maximum so both counters wrap during the run.
  const auto a =
      drive(wrapped, dd, {0.5, 0.1}, 10.0, 100.0, std::numeric_limits<std::int32_t>::max() - 1000);
  const auto b = drive(plain, dd, {0.5, 0.1}, 10.0, 100.0, 0);
  EXPECT_NEAR(a.x, b.x, 1e-9);
  EXPECT_NEAR(a.y, b.y, 1e-9);
  EXPECT_EQ(counter_delta(std::numeric_limits<std::int32_t>::min(),
                          std::numeric_limits<std::int32_t>::max()),
            1);
}

TEST(Odometry, CovarianceGrowsWithDistanceAndStaysSymmetric) {
  const DiffDrive dd(wheels());
  Odometry odom(dd);
  drive(odom, dd, {0.5, 0.2}, 2.0, 100.0);
  const auto p1 = odom.state().covariance;
  drive(odom, dd, {0.5, 0.2}, 8.0, 100.0);  // restarts from zero covariance
  const auto p2 = odom.state().covariance;
  EXPECT_GT(p2[0] + p2[4], p1[0] + p1[4]);
  EXPECT_GT(p2[8], p1[8]);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(p2[static_cast<std::size_t>(i * 3 + j)], p2[static_cast<std::size_t>(j * 3 + i)],
                  1e-15);
    }
    EXPECT_GE(p2[static_cast<std::size_t>(i * 4)], 0.0);
  }
}

}  // namespace
}  // namespace amr::control
