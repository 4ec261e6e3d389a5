#include "amr/core/angles.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace amr::core {
namespace {

TEST(NormalizeAngle, KeepsValuesInsideTheHalfOpenRange) {
  EXPECT_DOUBLE_EQ(normalize_angle(0.0), 0.0);
  EXPECT_DOUBLE_EQ(normalize_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(normalize_angle(-kPi), kPi);  // -pi folds onto +pi
  EXPECT_NEAR(normalize_angle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(normalize_angle(kTwoPi + 0.5), 0.5, 1e-12);
  EXPECT_NEAR(normalize_angle(-kTwoPi - 0.5), -0.5, 1e-12);
}

TEST(NormalizeAngle, RandomAnglesLandInRangeAndKeepTheirDirection) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> dist(-1000.0, 1000.0);
  for (int i = 0; i < 10000; ++i) {
    const double a = dist(rng);
    const double n = normalize_angle(a);
    ASSERT_GT(n, -kPi);
    ASSERT_LE(n, kPi);
    ASSERT_NEAR(std::cos(n), std::cos(a), 1e-9);
    ASSERT_NEAR(std::sin(n), std::sin(a), 1e-9);
  }
}

TEST(ShortestAngularDistance, TakesTheShortWayAcrossTheWrap) {
  EXPECT_NEAR(shortest_angular_distance(kPi - 0.1, -kPi + 0.1), 0.2, 1e-12);
  EXPECT_NEAR(shortest_angular_distance(-kPi + 0.1, kPi - 0.1), -0.2, 1e-12);
  EXPECT_NEAR(shortest_angular_distance(0.0, kPi / 2), kPi / 2, 1e-12);
  EXPECT_NEAR(shortest_angular_distance(1.0, 1.0), 0.0, 1e-12);
}

TEST(ShortestAngularDistance, AddingItReachesTheTarget) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> dist(-20.0, 20.0);
  for (int i = 0; i < 10000; ++i) {
    const double from = dist(rng);
    const double to = dist(rng);
    const double d = shortest_angular_distance(from, to);
    ASSERT_LE(std::abs(d), kPi + 1e-12);
    ASSERT_NEAR(std::cos(from + d), std::cos(to), 1e-9);
    ASSERT_NEAR(std::sin(from + d), std::sin(to), 1e-9);
  }
}

TEST(DegreesRadians, RoundTrip) {
  EXPECT_DOUBLE_EQ(deg_to_rad(180.0), kPi);
  EXPECT_DOUBLE_EQ(rad_to_deg(kPi / 2), 90.0);
}

}  // namespace
}  // namespace amr::core
