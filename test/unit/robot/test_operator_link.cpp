// Goal checks against the map and the status / fault text amrd publishes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "amr/core/cost_values.hpp"
#include "amr/robot/operator_link.hpp"

namespace amr::robot {
namespace {

core::Grid<std::uint8_t> map() {
  core::GridGeometry g;
  g.width = 40;
  g.height = 20;
  g.resolution_m = 0.1;
  g.origin = {-1.0, -1.0, 0.0};
  core::Grid<std::uint8_t> m(g, core::kFreeCost);
  m.at({20, 10}) = core::kLethalCost;  // (1.05, 0.05)
  m.at({5, 5}) = core::kUnknownCost;   // (-0.45, -0.45)
  return m;
}

TEST(GoalOnMap, InsideFreeOrUnknownIsAccepted) {
  EXPECT_TRUE(check_goal_on_map({0.0, 0.0, 1.0}, map()));
  EXPECT_TRUE(check_goal_on_map({-0.45, -0.45, 0.0}, map())) << "unknown: the planner decides";
}

TEST(GoalOnMap, OutsideOccupiedAndNonFiniteAreRejectedWithTheReason) {
  const auto outside = check_goal_on_map({3.5, 0.0, 0.0}, map());
  ASSERT_FALSE(outside);
  EXPECT_EQ(outside.error().code, core::ErrorCode::out_of_range);
  EXPECT_NE(outside.error().message.find("goal (3.5, 0): outside the map (40 x 20 cells of 0.1 m"),
            std::string::npos)
      << outside.error().message;
  EXPECT_FALSE(check_goal_on_map({0.0, -1.01, 0.0}, map()));
  const auto wall = check_goal_on_map({1.05, 0.05, 0.0}, map());
  ASSERT_FALSE(wall);
  EXPECT_NE(wall.error().message.find("on an occupied map cell (cost 254"), std::string::npos);
  EXPECT_FALSE(check_goal_on_map({0.0, 0.0, std::nan("")}, map()));
}

TEST(StatusText, FaultsComeFromTheSupervisorAndTheBus) {
  control::ControlOutputs c;
  c.bus = firmware_if::CycleStatus::ok;
  EXPECT_EQ(faults_of(c), "");
  c.bus = firmware_if::CycleStatus::stopped;  // a held robot is not a fault
  EXPECT_EQ(faults_of(c), "");
  c.state = control::SafetyState::fault;
  c.reason = control::StopReason::module_fault;
  c.bus = firmware_if::CycleStatus::bus_off;
  const std::string f = faults_of(c);
  EXPECT_NE(f.find(std::string(control::to_string(control::StopReason::module_fault))),
            std::string::npos)
      << f;
  EXPECT_NE(f.find("bus " + std::string(firmware_if::to_string(firmware_if::CycleStatus::bus_off))),
            std::string::npos)
      << f;
}

TEST(StatusText, CarriesTheNodeStatusAndTheLastGoal) {
  RobotStatus s;
  s.state = NodeState::waiting_for_region;
  s.waiting_for = "gate";
  s.step = 0;
  s.steps = 1;
  s.pose = {1.0, 2.0, 0.5};
  GoalDecision d;
  d.seq = 42;
  d.reason = "goal (9, 9): outside the map";
  const auto m = make_status("amr_a", s, {}, d, 123);
  EXPECT_EQ(m.robot_id, "amr_a");
  EXPECT_EQ(m.state, "waiting_for_region");
  EXPECT_EQ(m.waiting_for, "gate");
  EXPECT_EQ(m.goal_seq, 42U);
  EXPECT_EQ(m.goal_result, "rejected");
  EXPECT_EQ(m.goal_reason, d.reason);
  EXPECT_EQ(m.stamp_ns, 123);
  EXPECT_TRUE(comm::check_status(m));
  const auto none = make_status("amr_a", s, {}, std::nullopt, 0);
  EXPECT_EQ(none.goal_seq, 0U);
  EXPECT_EQ(none.goal_result, "");
}

TEST(StatusText, CarriesTheLocalizationHealth) {
  RobotStatus s;
  s.localization.cov_xx = 0.04;  // std 0.2 m
  s.localization.cov_yy = 0.01;
  s.localization.cov_yaw = 0.0025;
  s.localization.explained_fraction = 0.4;
  s.localization.beams_excluded_fleet = 17;
  s.localization.uncertain = true;
  const auto m = make_status("amr_a", s, {}, std::nullopt, 0);
  EXPECT_TRUE(m.loc_uncertain);
  EXPECT_DOUBLE_EQ(m.loc_std_xy_m, 0.2);
  EXPECT_DOUBLE_EQ(m.loc_std_yaw_rad, 0.05);
  EXPECT_DOUBLE_EQ(m.loc_explained, 0.4);
  EXPECT_EQ(m.loc_beams_excluded_fleet, 17U);
  EXPECT_TRUE(comm::check_status(m));
  s.localization.uncertain = false;
  EXPECT_FALSE(make_status("amr_a", s, {}, std::nullopt, 0).loc_uncertain);
  auto bad = m;
  bad.loc_std_xy_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(comm::check_status(bad));
}

TEST(ScanConversion, KeepsGeometryAndRanges) {
  comm::ScanSample in;
  in.angle_min_rad = -1.5F;
  in.angle_increment_rad = 0.5F;
  in.range_min_m = 0.1F;
  in.range_max_m = 8.0F;
  in.sensor_pose = {0.2, 0.0, 0.1};
  in.ranges_m = {1.0F, 2.0F, 3.0F};
  localization::LaserScan out;
  to_laser_scan(in, out);
  ASSERT_EQ(out.ranges.size(), 3U);
  EXPECT_DOUBLE_EQ(out.ranges[2], 3.0);
  EXPECT_DOUBLE_EQ(out.bearing(2), -0.5);
  EXPECT_DOUBLE_EQ(out.range_max, 8.0);
  EXPECT_DOUBLE_EQ(out.sensor_pose.x, 0.2);
}

}  // namespace
}  // namespace amr::robot
