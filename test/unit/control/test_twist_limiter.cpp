#include "amr/control/twist_limiter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace amr::control {
namespace {

config::ControlConfig limits() {
  config::ControlConfig c;
  c.max_vel_x = 1.0;
  c.min_vel_x = -0.3;
  c.max_vel_theta = 1.5;
  c.acc_lim_x = 1.0;
  c.decel_lim_x = 2.0;
  c.acc_lim_theta = 3.0;
  c.decel_lim_theta = 4.0;
  return c;
}

TEST(TwistLimiter, StepCommandProducesTheAccelerationRamp) {
  TwistLimiter limiter(limits());
  const double dt = 0.01;
  for (int i = 1; i <= 50; ++i) {
    const auto out = limiter.step({0.8, 0.0}, dt);
    ASSERT_NEAR(out.v, std::min(0.8, i * dt * 1.0), 1e-12) << "cycle " << i;
  }
  // 0.8 reached after 80 cycles and held.
  for (int i = 0; i < 40; ++i) {
    limiter.step({0.8, 0.0}, dt);
  }
  EXPECT_NEAR(limiter.current().v, 0.8, 1e-12);
}

TEST(TwistLimiter, VelocityBoundsAndNonFiniteCommands) {
  TwistLimiter limiter(limits());
  for (int i = 0; i < 500; ++i) {
    limiter.step({5.0, -9.0}, 0.01);
  }
  EXPECT_NEAR(limiter.current().v, 1.0, 1e-12);
  EXPECT_NEAR(limiter.current().w, -1.5, 1e-12);
  for (int i = 0; i < 500; ++i) {
    limiter.step({-5.0, std::numeric_limits<double>::quiet_NaN()}, 0.01);
  }
  EXPECT_NEAR(limiter.current().v, -0.3, 1e-12);
  EXPECT_NEAR(limiter.current().w, 0.0, 1e-12);  // NaN means stop, never NaN out
}

TEST(TwistLimiter, DecelerationAppliesWhenSlowingAndWhenReversing) {
  TwistLimiter limiter(limits());
  limiter.reset({0.5, 0.0});
  limiter.step({0.0, 0.0}, 0.1);
  EXPECT_NEAR(limiter.current().v, 0.3, 1e-12);  // 2.0 m/s^2 * 0.1 s
  limiter.reset({0.1, 0.0});
  // Crossing zero: 0.05 s of deceleration to 0, then 0.05 s of acceleration backwards.
  limiter.step({-0.3, 0.0}, 0.1);
  EXPECT_NEAR(limiter.current().v, -0.05, 1e-12);
}

TEST(TwistLimiter, StopFromHalfAMetrePerSecondWithinTheDecelerationDistance) {
  TwistLimiter limiter(limits());
  limiter.reset({0.5, 0.0});
  double distance = 0.0;
  int cycles = 0;
  while (limiter.current().v > 0.0 && cycles < 1000) {
    const double before = limiter.current().v;
    limiter.stop_step(0.01);
    distance += 0.5 * (before + limiter.current().v) * 0.01;
    ++cycles;
  }
  EXPECT_EQ(cycles, 25);  // 0.5 / 2.0 = 0.25 s
  EXPECT_NEAR(distance, 0.5 * 0.5 / (2 * 2.0), 1e-9);
}

TEST(TwistLimiter, JerkLimitSmoothsTheRampWithoutOvershoot) {
  auto c = limits();
  c.jerk_lim_x = 5.0;
  TwistLimiter limiter(c);
  double last_accel = 0.0;
  double max_v = 0.0;
  for (int i = 0; i < 300; ++i) {
    const double before = limiter.current().v;
    limiter.step({0.6, 0.0}, 0.01);
    const double accel = (limiter.current().v - before) / 0.01;
    if (limiter.current().v < 0.6) {
      ASSERT_LE(std::abs(accel - last_accel), 5.0 * 0.01 + 1e-9) << "cycle " << i;
      ASSERT_LE(accel, 1.0 + 1e-9);
    }
    last_accel = accel;
    max_v = std::max(max_v, limiter.current().v);
  }
  EXPECT_NEAR(limiter.current().v, 0.6, 1e-12);
  EXPECT_LE(max_v, 0.6 + 1e-12);
}

}  // namespace
}  // namespace amr::control
