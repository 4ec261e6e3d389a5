#include "amr/core/lane_rule.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "amr/core/angles.hpp"

namespace amr::core {
namespace {

TEST(LaneRule, FollowsAlgorithmOneAroundTheCircle) {
  const LaneRule rule;
  const double lane = deg_to_rad(30.0);
  for (int deg = -360; deg <= 360; ++deg) {
    const double yaw = deg_to_rad(static_cast<double>(deg));
    const double c = std::cos(yaw - lane);
    const std::uint8_t expected = c >= 0.4 ? 0 : (c <= -0.4 ? 254 : 128);
    ASSERT_EQ(lane_cost(yaw, lane, rule), expected) << "yaw " << deg << " deg";
  }
}

TEST(LaneRule, ThresholdsThemselvesBelongToTheOuterBands) {
  const LaneRule rule;
  // cos(yaw) exactly 0.4 and -0.4 (acos keeps them exact to within one ulp; nudge inward).
  const double at_forward = std::acos(0.4) - 1e-12;
  const double at_backward = std::acos(-0.4) + 1e-12;
  EXPECT_EQ(lane_cost(at_forward, 0.0, rule), 0);
  EXPECT_EQ(lane_cost(at_backward, 0.0, rule), 254);
  EXPECT_EQ(lane_cost(std::acos(0.4) + 1e-9, 0.0, rule), 128);
  EXPECT_EQ(lane_cost(std::acos(-0.4) - 1e-9, 0.0, rule), 128);
}

TEST(LaneRule, PixelsAreHundredthsOfADegree) {
  const LaneRule rule;
  EXPECT_NEAR(lane_pixel_to_rad(9000), kPi / 2, 1e-12);
  EXPECT_NEAR(lane_pixel_to_rad(35999), deg_to_rad(359.99), 1e-12);
  EXPECT_EQ(lane_pixel_cost(kPi / 2, 9000, rule), 0);     // with the lane
  EXPECT_EQ(lane_pixel_cost(-kPi / 2, 9000, rule), 254);  // against it
  EXPECT_EQ(lane_pixel_cost(0.0, 9000, rule), 128);       // across it
  EXPECT_EQ(lane_pixel_cost(-kPi / 2, kNoLane, rule), 0);
  EXPECT_EQ(lane_pixel_cost(-kPi / 2, 36000, rule), 0);  // invalid pixels never block
}

TEST(LaneRule, CustomThresholdsAndCosts) {
  LaneRule rule;
  rule.forward_cos = 0.9;
  rule.backward_cos = 0.0;
  rule.cost_across = 50;
  rule.cost_against = 200;
  EXPECT_EQ(lane_cost(deg_to_rad(20.0), 0.0, rule), 0);
  EXPECT_EQ(lane_cost(deg_to_rad(45.0), 0.0, rule), 50);
  EXPECT_EQ(lane_cost(deg_to_rad(100.0), 0.0, rule), 200);
}

}  // namespace
}  // namespace amr::core
