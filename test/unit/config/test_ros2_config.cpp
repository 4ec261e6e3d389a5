// comm.ros2: the ROS 2 face's keys in robot.yaml and traffic.yaml.
#include "amr/config/ros2_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "amr/config/config_error.hpp"
#include "amr/config/robot_config.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace amr::config {
namespace {

using test_support::TempDir;
using ::testing::HasSubstr;

std::string error_of(const std::filesystem::path& file) {
  try {
    (void)load_robot_config(file);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Ros2Config, OffByDefaultWithNav2StyleNames) {
  const Ros2Config c;
  EXPECT_FALSE(c.enabled);
  EXPECT_EQ(c.ros_namespace, "/{robot}");
  EXPECT_EQ(expand_robot(c.odom_frame, "amr_a"), "amr_a/odom");
  EXPECT_EQ(expand_robot(c.base_frame, "amr_a"), "amr_a/base_link");
  EXPECT_EQ(c.map_frame, "map");
  EXPECT_EQ(server_comm_defaults().ros2.ros_namespace, "");
}

TEST(Ros2Config, ExpandReplacesEveryPlaceholder) {
  EXPECT_EQ(expand_robot("/site/{robot}/x/{robot}", "r1"), "/site/r1/x/r1");
  EXPECT_EQ(expand_robot("plain", "r1"), "plain");
  EXPECT_EQ(expand_robot("", "r1"), "");
}

TEST(Ros2Config, ReadFromRobotYaml) {
  TempDir dir;
  const auto c = load_robot_config(
      dir.write("r.yaml",
                "comm:\n  ros2: {enabled: true, namespace: \"/site/{robot}\", odom_frame: odom,\n"
                "         costmap_rate_hz: 2.5, tf_rate_hz: 30, scan_mount: [0.2, 0.0, 3.14]}\n"));
  EXPECT_TRUE(c.comm.ros2.enabled);
  EXPECT_EQ(c.comm.ros2.ros_namespace, "/site/{robot}");
  EXPECT_EQ(c.comm.ros2.odom_frame, "odom");
  EXPECT_DOUBLE_EQ(c.comm.ros2.costmap_rate_hz, 2.5);
  EXPECT_DOUBLE_EQ(c.comm.ros2.tf_rate_hz, 30.0);
  EXPECT_DOUBLE_EQ(c.comm.ros2.scan_mount[0], 0.2);
  EXPECT_DOUBLE_EQ(c.comm.ros2.scan_mount[2], 3.14);
}

TEST(Ros2Config, BadNamesAndRatesNameTheField) {
  TempDir dir;
  const auto message = error_of(dir.write(
      "r.yaml",
      "comm:\n  ros2: {namespace: \"/a//b\", base_frame: /base_link, map_frame: \"9map\",\n"
      "         tf_rate_hz: 0, costmap_rate_hz: -1, scan_mount: [0, 0], colour: red}\n"));
  EXPECT_THAT(message, HasSubstr("comm.ros2.namespace: expected a ROS 2 namespace"));
  EXPECT_THAT(message, HasSubstr("got \"/a//b\""));
  EXPECT_THAT(message, HasSubstr("comm.ros2.base_frame: expected a tf2 frame id"));
  EXPECT_THAT(message, HasSubstr("comm.ros2.map_frame: expected a tf2 frame id"));
  EXPECT_THAT(message, HasSubstr("comm.ros2.tf_rate_hz"));
  EXPECT_THAT(message, HasSubstr("comm.ros2.costmap_rate_hz"));
  EXPECT_THAT(message, HasSubstr("comm.ros2.scan_mount"));
  EXPECT_THAT(message, HasSubstr("comm.ros2.colour"));
}

TEST(Ros2Config, TheMovedTopicsNamespaceIsRefused) {
  TempDir dir;
  for (const char* ns : {"/amr", "amr", "\"/amr/{robot}\"", "/amr/x"}) {
    EXPECT_THAT(
        error_of(dir.write("r.yaml", std::string("comm:\n  ros2: {namespace: ") + ns + "}\n")),
        HasSubstr("comm.ros2.namespace: expected a namespace outside /amr"))
        << ns;
  }
  EXPECT_EQ(error_of(dir.write("r.yaml", "comm:\n  ros2: {namespace: /amrs}\n")), "");
}

TEST(Ros2Config, RootAndRelativeNamespacesAreAccepted) {
  TempDir dir;
  for (const char* ns : {"\"\"", "/", "fleet", "\"/fleet/{robot}\"", "\"{robot}\""}) {
    EXPECT_EQ(
        error_of(dir.write("r.yaml", std::string("comm:\n  ros2: {namespace: ") + ns + "}\n")), "")
        << ns;
  }
}

}  // namespace
}  // namespace amr::config
