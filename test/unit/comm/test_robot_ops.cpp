// The amrd topics: names, QoS and the checks both directions of the wire apply.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "amr/comm/qos.hpp"
#include "amr/comm/robot_ops.hpp"

namespace amr::comm {
namespace {

TEST(RobotOpsTopics, PerRobotNamesAndQos) {
  EXPECT_EQ(ros_name(Topic::goal, "amr_a"), "/amr_a/goal");
  EXPECT_EQ(dds_name(Topic::status, "amr_a"), "rt/amr_a/status");
  EXPECT_EQ(ros_name(Topic::scan, "amr_b"), "/amr_b/scan");
  EXPECT_EQ(ros_name(Topic::pose, "amr_b"), "/amr_b/pose");
  EXPECT_TRUE(per_robot(Topic::goal));
  EXPECT_FALSE(per_robot(Topic::map));
  EXPECT_TRUE(topic_qos(Topic::goal).reliable);
  EXPECT_FALSE(topic_qos(Topic::goal).transient_local) << "an old goal must not replay";
  EXPECT_TRUE(topic_qos(Topic::status).transient_local) << "a late operator sees the newest";
  EXPECT_FALSE(topic_qos(Topic::scan).reliable);
  EXPECT_EQ(dds_name(Topic::plan, "amr_b"), "rt/amr_b/plan");
  EXPECT_TRUE(per_robot(Topic::plan));
  EXPECT_TRUE(topic_qos(Topic::plan).reliable);
  EXPECT_TRUE(topic_qos(Topic::plan).transient_local) << "a late dashboard / rviz2 sees it";
}

TEST(RobotOpsChecks, PlansNameTheBadField) {
  PlanSample p;
  p.robot_id = "amr_a";
  p.poses = {{0.0, 0.0, 0.0}};
  EXPECT_TRUE(check_plan(p));
  p.poses[0].yaw = std::numeric_limits<double>::infinity();
  ASSERT_FALSE(check_plan(p));
  EXPECT_EQ(check_plan(p).error().message,
            "plan.poses: expected finite x, y, yaw in every pose, from amr_a");
  p.poses.assign(kMaxPlanPoses + 1, core::Pose2{});
  ASSERT_FALSE(check_plan(p));
  EXPECT_EQ(check_plan(p).error().message, "plan.poses: 10001 poses, at most 10000");
  p.poses.clear();
  p.robot_id = "9lives";
  EXPECT_FALSE(check_plan(p));
}

GoalSample goal() {
  GoalSample g;
  g.robot_id = "amr_a";
  g.seq = 1;
  g.goal = {1.0, 2.0, 0.5};
  return g;
}

TEST(RobotOpsChecks, GoalsNameTheBadField) {
  EXPECT_TRUE(check_goal(goal()));
  auto g = goal();
  g.goal.x = std::nan("");
  ASSERT_FALSE(check_goal(g));
  EXPECT_EQ(check_goal(g).error().message, "goal.x_m: expected a finite number, got nan");
  g = goal();
  g.goal.yaw = std::numeric_limits<double>::infinity();
  EXPECT_NE(check_goal(g).error().message.find("goal.yaw_rad"), std::string::npos);
  g = goal();
  g.seq = 0;
  EXPECT_EQ(check_goal(g).error().message, "goal.seq: expected > 0, got 0");
  g = goal();
  g.robot_id = "9lives";
  EXPECT_NE(check_goal(g).error().message.find("goal.robot_id"), std::string::npos);
}

TEST(RobotOpsChecks, StatusAndScans) {
  RobotStatusSample s;
  s.robot_id = "amr_a";
  EXPECT_TRUE(check_status(s));
  s.pose.y = std::nan("");
  EXPECT_FALSE(check_status(s));

  ScanSample scan;
  scan.range_max_m = 10.0F;
  scan.angle_increment_rad = 0.01F;
  scan.ranges_m = {1.0F, std::numeric_limits<float>::infinity(), std::nanf("")};
  EXPECT_TRUE(check_scan(scan)) << "REP 117 special values are data";
  auto bad = scan;
  bad.range_max_m = 0.0F;
  EXPECT_NE(check_scan(bad).error().message.find("scan.range_max_m"), std::string::npos);
  bad = scan;
  bad.ranges_m.clear();
  EXPECT_NE(check_scan(bad).error().message.find("scan.ranges_m"), std::string::npos);
  bad = scan;
  bad.angle_min_rad = std::nanf("");
  EXPECT_FALSE(check_scan(bad));
  bad = scan;
  bad.sensor_pose.x = std::nan("");
  EXPECT_FALSE(check_scan(bad));
}

}  // namespace
}  // namespace amr::comm
