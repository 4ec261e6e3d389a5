#include <gtest/gtest.h>

#include <cmath>

#include "amr/core/angles.hpp"
#include "amr/costmap/lane_layer.hpp"
#include "test_helpers.hpp"

namespace amr::costmap {
namespace {

using testing::geometry;
using testing::ms;

TEST(LaneLayer, EveryCellFollowsAlgorithmOneForYawsAroundTheCircle) {
  // 200 x 180 cells holding every direction 0..35999 once, plus "no lane" cells.
  const auto g = geometry(200, 181, 0.05, {-3.0, 4.5, 0.0});
  core::Grid<std::uint16_t> lanes(g, core::kNoLane);
  for (std::uint16_t p = 0; p <= core::kMaxLanePixel; ++p) {
    lanes[p] = p;
  }
  const core::LaneRule rule;
  LayeredCostmap m({g, false, "me"});
  auto& lane = m.add_layer<LaneLayer>(rule, 0.05);
  lane.set_reference_geometry(g);
  ASSERT_TRUE(lane.set_lanes(lanes, ms(1)).ok());
  for (int k = 0; k < 24; ++k) {
    const double yaw = core::normalize_angle(-core::kPi + k * core::kTwoPi / 24.0 + 0.01);
    ASSERT_TRUE(m.set_robot_pose({0.0, 5.0, yaw}, 0.3, ms(2 + k)).ok());
    m.update(ms(2 + k));
    const SnapshotHandle s = m.acquire();
    for (std::size_t i = 0; i < lanes.size(); ++i) {
      ASSERT_EQ(s->costs()[i], core::lane_pixel_cost(lane.computed_yaw(), lanes[i], rule))
          << "cell " << i << " yaw " << yaw;
    }
    EXPECT_EQ(s->costs()[lanes.size() - 1], 0);  // no lane: free
  }
}

TEST(LaneLayer, ThresholdsExactlyAndYawStep) {
  const auto g = geometry(3, 1, 0.1);
  core::Grid<std::uint16_t> lanes(g, core::kNoLane);
  lanes[0] = 0;      // lane along +x
  lanes[1] = 18000;  // lane along -x
  core::LaneRule rule;
  rule.forward_cos = 0.5;  // exactly representable angle: acos(0.5) = 60 deg
  rule.backward_cos = -0.5;
  LayeredCostmap m({g, false, "me"});
  auto& lane = m.add_layer<LaneLayer>(rule, 0.1);
  ASSERT_TRUE(lane.set_lanes(lanes, ms(1)).ok());
  const double at_forward = std::acos(0.5);
  ASSERT_TRUE(m.set_robot_pose({0.0, 0.0, at_forward}, 0.3, ms(1)).ok());
  m.update(ms(1));
  auto s = m.acquire();
  EXPECT_EQ(s->costs()[0], core::lane_cost(at_forward, 0.0, rule));
  EXPECT_EQ(s->costs()[1], core::lane_cost(at_forward, core::kPi, rule));
  EXPECT_EQ(s->costs()[2], 0);
  s.release();
  // A yaw change within the step keeps the costs (and the yaw they were computed for).
  ASSERT_TRUE(m.set_robot_pose({0.0, 0.0, at_forward + 0.09}, 0.3, ms(2)).ok());
  m.update(ms(2));
  EXPECT_DOUBLE_EQ(lane.computed_yaw(), at_forward);
  ASSERT_TRUE(m.set_robot_pose({0.0, 0.0, core::kPi}, 0.3, ms(3)).ok());
  m.update(ms(3));
  s = m.acquire();
  EXPECT_EQ(s->costs()[0], rule.cost_against);
  EXPECT_EQ(s->costs()[1], rule.cost_with);
}

}  // namespace
}  // namespace amr::costmap
