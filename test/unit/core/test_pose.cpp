#include "amr/core/pose.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "amr/core/angles.hpp"

namespace amr::core {
namespace {

void expect_pose_near(const Pose2& a, const Pose2& b, double tol = 1e-9) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(shortest_angular_distance(a.yaw, b.yaw), 0.0, tol);
}

TEST(Pose2, ComposeWithKnownValues) {
  const Pose2 a{1.0, 2.0, kPi / 2};
  const Pose2 b{1.0, 0.0, kPi / 2};
  expect_pose_near(compose(a, b), {1.0, 3.0, kPi});
}

TEST(Pose2, InverseAndRelativeUndoCompose) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> pos(-50.0, 50.0);
  std::uniform_real_distribution<double> ang(-kPi, kPi);
  for (int i = 0; i < 1000; ++i) {
    const Pose2 a{pos(rng), pos(rng), ang(rng)};
    const Pose2 b{pos(rng), pos(rng), ang(rng)};
    expect_pose_near(compose(a, inverse(a)), {0.0, 0.0, 0.0}, 1e-9);
    expect_pose_near(compose(a, relative(a, b)), b, 1e-9);
    const Vec2 p{pos(rng), pos(rng)};
    const Vec2 back = inverse_transform_point(a, transform_point(a, p));
    EXPECT_NEAR(back.x, p.x, 1e-9);
    EXPECT_NEAR(back.y, p.y, 1e-9);
  }
}

TEST(Pose2, FinitenessCheck) {
  EXPECT_TRUE(is_finite(Pose2{1, 2, 3}));
  EXPECT_FALSE(is_finite(Pose2{std::numeric_limits<double>::quiet_NaN(), 0, 0}));
  EXPECT_FALSE(is_finite(Pose2{0, 0, std::numeric_limits<double>::infinity()}));
  EXPECT_FALSE(is_finite(Twist2{0, std::numeric_limits<double>::quiet_NaN()}));
}

}  // namespace
}  // namespace amr::core
