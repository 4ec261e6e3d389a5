// The node's localization path: the other robots from /multi_robot reach AMCL at the scan's
// stamp (moved on by their speed), and AMCL's health reaches the node's status.
#include <gtest/gtest.h>

#include <chrono>

#include "amr/localization/ray_caster.hpp"
#include "amr/robot/robot_node.hpp"
#include "node_rig.hpp"

namespace amr::robot {
namespace {

using namespace std::chrono_literals;
using testing::NodeRig;

/// A 360-beam scan of the room from `pose` (the other robot is left out: the rays that would
/// hit it pass its disc either way).
localization::LaserScan room_scan(const comm::Grid8Sample& map, const core::Pose2& pose) {
  localization::LaserScan scan;
  scan.angle_min = -core::kPi;
  scan.angle_increment = core::kTwoPi / 360.0;
  scan.range_min = 0.05;
  scan.range_max = 12.0;
  localization::cast_scan(map.grid, pose, 360, scan);
  return scan;
}

/// Sends one other robot, `v_mps` along -y from (4, 5), stamped `age` before `now`.
void send_other(NodeRig& rig, core::Nanoseconds now, double v_mps, std::chrono::nanoseconds age) {
  comm::FleetEntry other;
  other.pose.robot_id = "amr_b";
  other.pose.pose = {4.0, 5.0, -core::kPi / 2.0};  // outside the room, 1 m above its top wall
  other.pose.twist = {v_mps, 0.0};
  other.pose.radius_m = 0.35;
  other.pose.stamp_ns = (now - age).count();
  ASSERT_TRUE(rig.server->publish_multi_robot({other}, other.pose.stamp_ns));
  (void)rig.bus.pump();
}

TEST(RobotLocalization, OtherRobotsReachAmclWhereTheyAreAtTheScansStamp) {
  NodeRig rig;
  RobotNode node(rig.options(), *rig.driver, *rig.port, rig.inbox, rig.map);
  const core::Nanoseconds now{10'000'000'000};
  // Sent half a second ago at 4 m/s heading down: at the scan it stands at (4, 3), in the room.
  send_other(rig, now, 4.0, 500ms);
  node.plan_cycle(now);  // drains the inbox: the fleet goes to the layers and to AMCL
  node.on_scan(room_scan(rig.map, {1.0, 2.0, 0.0}), now);
  const localization::LocalizationHealth moved = node.localization_health();
  EXPECT_GT(moved.beams_excluded_fleet, 2U);
  EXPECT_EQ(moved.sensor_updates, 1U);
  EXPECT_FALSE(moved.uncertain);
  EXPECT_GT(moved.explained_fraction, 0.9);

  // The status carries it (after the next planning cycle).
  node.plan_cycle(now + 100ms);
  EXPECT_EQ(node.status().localization.beams_excluded_fleet, moved.beams_excluded_fleet);
  EXPECT_FALSE(node.status().localization.uncertain);
}

TEST(RobotLocalization, AStandingRobotOutsideTheRoomHidesNoBeam) {
  // The same robot standing still (or sent just now): it is where it was sent, behind the
  // wall, and no beam reaches it.
  NodeRig rig;
  RobotNode node(rig.options(), *rig.driver, *rig.port, rig.inbox, rig.map);
  const core::Nanoseconds now{10'000'000'000};
  send_other(rig, now, 0.0, 500ms);
  node.plan_cycle(now);
  node.on_scan(room_scan(rig.map, {1.0, 2.0, 0.0}), now);
  EXPECT_EQ(node.localization_health().beams_excluded_fleet, 0U);
  EXPECT_EQ(node.localization_health().sensor_updates, 1U);
}

}  // namespace
}  // namespace amr::robot
