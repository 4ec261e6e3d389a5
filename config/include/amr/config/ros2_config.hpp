#pragma once

#include <array>
#include <string>

namespace amr::config {

class MapReader;

/// The ROS 2 face (`comm.ros2` in robot.yaml and traffic.yaml, docs/ros2.md): the same
/// participants also speak ROS 2 types on ROS 2 names, so rviz2, `ros2 topic echo`, a vendor's
/// ROS 2 lidar driver and rviz2's goal tools work with no bridge. Off by default: then no
/// ROS 2 topic exists and nothing else changes. On, DESIGN.md's `/map` and `/<robot>/scan`
/// carry the ROS 2 types and the product's own map and scan move to `/amr/map` and
/// `/amr/<robot>/scan` (one name never carries two types), so a site turns it on for the
/// server and every robot together.
///
/// Names may contain `{robot}`, replaced by the robot's id (on the server there is none:
/// `{robot}` is refused there).
struct Ros2Config {
  bool enabled = false;
  /// ROS 2 namespace of the topics ("/{robot}" on a robot: /amr_a/odom; "" on the server:
  /// /map). `/tf` and `/tf_static` are always at the root, where rviz2 and tf2 look.
  std::string ros_namespace = "/{robot}";
  std::string map_frame = "map";
  std::string odom_frame = "{robot}/odom";
  std::string base_frame = "{robot}/base_link";
  /// [Hz] the most often a costmap is published (only when it changed); 0 = never.
  double costmap_rate_hz = 1.0;
  /// [Hz] odom and /tf (map -> odom -> base_link); amcl_pose goes out on each new estimate.
  /// amrd sends them from its planning thread (10 Hz): above that rate, the planning rate is
  /// the effective one.
  double tf_rate_hz = 10.0;
  /// [m, m, rad] the lidar's mounting pose on the base, for a ROS 2 `scan` whose frame
  /// `/tf_static` does not name (a transform base_frame -> the scan's frame_id wins).
  std::array<double, 3> scan_mount{0.0, 0.0, 0.0};
  bool operator==(const Ros2Config&) const = default;
};

/// `text` with every `{robot}` replaced by `robot_id`.
std::string expand_robot(const std::string& text, const std::string& robot_id);

/// `comm.ros2` of a robot (robot.yaml: `{robot}` allowed) or of the server (traffic.yaml:
/// `robot_placeholder_allowed` false: the namespace defaults to the root, and only enabled,
/// namespace and map_frame are its keys).
void read_section(MapReader& reader, Ros2Config& config, bool robot_placeholder_allowed);

}  // namespace amr::config
