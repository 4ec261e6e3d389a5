// The flood on what amrd reads while its ROS 2 face is on (comm.ros2): sensor_msgs/LaserScan on
// /<robot>/scan, goal_pose, initialpose and /tf_static, the ROS 2 types a lidar driver and
// rviz2 write, and the product's own map and scan where the face moves them (/amr/map,
// /amr/<robot>/scan). Same bar as the flood without the face: amrd stays up, counts each
// topic's drops in its status and still takes a goal and reports its pose.
#include <gtest/gtest.h>

#include <mutex>
#include <optional>

#include "amr/comm/robot_ops.hpp"
#include "amr/msg/amr_msgsPubSubTypes.h"
#include "amr/msg/ros2_msgsPubSubTypes.h"
#include "flood_fixture.hpp"
#include "server_process.hpp"

namespace amr {
namespace {

using namespace std::chrono_literals;
using namespace flood;

std::vector<Target> ros2_face_targets() {
  sensor_msgs::msg::dds_::LaserScan_ scan;
  scan.header().frame_id("amr_a/laser");
  scan.angle_increment(0.1F);
  scan.range_max(10.0F);
  scan.ranges({1.0F, 2.0F});
  geometry_msgs::msg::dds_::PoseStamped_ goal;
  goal.header().frame_id("map");
  goal.pose().orientation().w(1.0);
  geometry_msgs::msg::dds_::PoseWithCovarianceStamped_ initial;
  initial.header().frame_id("map");
  initial.pose().pose().orientation().w(1.0);
  initial.pose().covariance()[0] = 0.1;
  tf2_msgs::msg::dds_::TFMessage_ tf;
  tf.transforms().resize(1);
  tf.transforms()[0].header().frame_id("amr_a/base_link");
  tf.transforms()[0].child_frame_id("amr_a/laser");
  msg::Grid8 g;
  g.frame_id("map");
  g.geometry().width(2);
  g.geometry().height(2);
  g.geometry().resolution_m(0.05);
  g.data({0, 0, 0, 0});
  msg::LaserScan own_scan;
  own_scan.ranges_m({1.0F, 2.0F});
  return {
      {comm::Topic::ros_scan, "amr_a", "sensor_msgs::msg::dds_::LaserScan_",
       test::serialized<sensor_msgs::msg::dds_::LaserScan_PubSubType>(scan)},
      {comm::Topic::ros_goal_pose, "amr_a", "geometry_msgs::msg::dds_::PoseStamped_",
       test::serialized<geometry_msgs::msg::dds_::PoseStamped_PubSubType>(goal)},
      {comm::Topic::ros_initialpose, "amr_a",
       "geometry_msgs::msg::dds_::PoseWithCovarianceStamped_",
       test::serialized<geometry_msgs::msg::dds_::PoseWithCovarianceStamped_PubSubType>(initial)},
      {comm::Topic::ros_tf_static, "", "tf2_msgs::msg::dds_::TFMessage_",
       test::serialized<tf2_msgs::msg::dds_::TFMessage_PubSubType>(tf)},
      {comm::Topic::map, "", "amr::msg::Grid8", test::serialized<msg::Grid8PubSubType>(g)},
      {comm::Topic::scan, "amr_a", "amr::msg::LaserScan",
       test::serialized<msg::LaserScanPubSubType>(own_scan)}};
}

TEST_F(MalformedFlood, WithTheRos2FaceAmrdDropsEveryMalformedSampleOnItsRos2Inputs) {
  enable_ros2_face();
  auto server =
      test::start_traffic_server(AMR_TRAFFIC_SERVER, dir_.path() / "traffic.yaml", socket_, 15s);
  auto amrd = start_amrd();
  ASSERT_FALSE(HasFailure());

  const auto targets = ros2_face_targets();
  const auto written = flood(targets);
  for (const auto& t : targets) {
    EXPECT_EQ(written.at(name_of(t)), kSamplesPerTopic) << name_of(t);
  }

  // amrd is alive: it takes a goal and reports its pose, and its status names what it dropped.
  const std::string summary = amrd_alive_and_dropped(*amrd, 78);
  ASSERT_FALSE(summary.empty());
  std::printf("amrd (ROS 2 face) status malformed: %s\n", summary.c_str());
  for (const auto& t : targets) {
    const std::string name = name_of(t);
    EXPECT_GT(status_malformed(summary, name), 0) << name << " not counted in: " << summary;
    if (comm::topic_qos(t.topic).reliable) {
      EXPECT_EQ(status_malformed(summary, name), static_cast<long long>(kSamplesPerTopic))
          << "reliable: every malformed sample reaches the reader: " << summary;
    }
  }
  EXPECT_EQ(amrd->signal_and_wait(SIGINT, 20s), 0) << joined(*amrd);
  EXPECT_EQ(server->signal_and_wait(SIGINT, 10s), 0) << joined(*server);
}

}  // namespace
}  // namespace amr
