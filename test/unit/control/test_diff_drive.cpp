#include "amr/control/diff_drive.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace amr::control {
namespace {

config::WheelsConfig wheels() {
  config::WheelsConfig c;
  c.radius_m = 0.1;
  c.track_width_m = 0.5;
  c.gear_ratio = 10.0;
  c.encoder_counts_per_rev = 4096;
  c.max_wheel_speed_rad_s = 10.0;
  return c;
}

TEST(DiffDrive, TwistToWheelsAndBack) {
  const DiffDrive drive(wheels());
  const auto w = drive.to_wheels({0.5, 1.0});
  EXPECT_NEAR(w.left_rad_s, (0.5 - 0.25) / 0.1, 1e-12);
  EXPECT_NEAR(w.right_rad_s, (0.5 + 0.25) / 0.1, 1e-12);
  const auto t = drive.to_body(w);
  EXPECT_NEAR(t.v, 0.5, 1e-12);
  EXPECT_NEAR(t.w, 1.0, 1e-12);
}

TEST(DiffDrive, SaturationKeepsCurvature) {
  const DiffDrive drive(wheels());
  const core::Twist2 fast{2.0, 2.0};  // needs 25 rad/s on the right wheel
  const auto saturated = drive.saturate(drive.to_wheels(fast));
  EXPECT_NEAR(std::max(std::abs(saturated.left_rad_s), std::abs(saturated.right_rad_s)), 10.0,
              1e-12);
  const auto t = drive.to_body(saturated);
  EXPECT_NEAR(t.w / t.v, fast.w / fast.v, 1e-12);
  const auto slow = drive.to_wheels({0.1, 0.0});
  EXPECT_DOUBLE_EQ(drive.saturate(slow).left_rad_s, slow.left_rad_s);
}

TEST(DiffDrive, ModuleUnits) {
  auto c = wheels();
  const DiffDrive rpm(c);
  // 1 wheel rev/s = 10 motor rev/s = 600 rpm.
  EXPECT_EQ(rpm.to_module_velocity(2.0 * M_PI, false), 600);
  EXPECT_EQ(rpm.to_module_velocity(2.0 * M_PI, true), -600);
  EXPECT_NEAR(rpm.from_module_velocity(600, false), 2.0 * M_PI, 1e-9);
  c.velocity_unit = "0.1rpm";
  EXPECT_EQ(DiffDrive(c).to_module_velocity(2.0 * M_PI, false), 6000);
  c.velocity_unit = "counts_per_s";
  EXPECT_EQ(DiffDrive(c).to_module_velocity(2.0 * M_PI, false), 40960);
  EXPECT_NEAR(rpm.counts_to_wheel_rad(40960.0), 2.0 * M_PI, 1e-12);
}

}  // namespace
}  // namespace amr::control
