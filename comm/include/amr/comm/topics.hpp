#pragma once

#include <string>
#include <string_view>

namespace amr::comm {

/// The topics of DESIGN.md. QoS per topic comes from topic_qos() (qos.hpp).
enum class Topic {
  map,
  prohibition_mask,
  lane_mask,
  regions,
  pose,  ///< one per robot: /<robot>/pose
  multi_robot,
  ticket,
  ticket_reply,
  region_state,
  goal,    ///< one per robot: /<robot>/goal (operator -> amrd)
  status,  ///< one per robot: /<robot>/status (amrd -> operators)
  scan,    ///< one per robot: /<robot>/scan (lidar driver or simulator -> amrd)
  /// One per robot: /<robot>/fleet, the robots near it (server -> robot; relay_radius_m).
  fleet,
  /// One per robot: /<robot>/ticket_reply, that robot's replies only (server -> robot;
  /// the server's ticket_reply_per_robot).
  own_ticket_reply,
  /// One per robot: /<robot>/plan, its global plan as nav_msgs/Path (amrd -> operators,
  /// the dashboard, rviz2).
  plan,

  // The ROS 2 face (comm.ros2, docs/ros2.md): ROS 2 types on ROS 2 names. For these the
  // second argument of ros_name() / dds_name() is the ROS 2 namespace ("amr_a", "site/amr_a",
  // "" for the root), not a robot id; /tf and /tf_static ignore it.
  ros_map,             ///< <ns>/map: nav_msgs/OccupancyGrid (server)
  ros_keepout_mask,    ///< <ns>/keepout_filter_mask: OccupancyGrid (server)
  ros_keepout_info,    ///< <ns>/keepout_filter_info: nav2_msgs/CostmapFilterInfo (server)
  ros_lane_mask,       ///< <ns>/lane_filter_mask: OccupancyGrid (server)
  ros_lane_info,       ///< <ns>/lane_filter_info: CostmapFilterInfo (server)
  ros_regions,         ///< <ns>/traffic/regions: visualization_msgs/MarkerArray (server)
  ros_local_costmap,   ///< <ns>/local_costmap/costmap: OccupancyGrid (robot)
  ros_global_costmap,  ///< <ns>/global_costmap/costmap: OccupancyGrid (robot)
  ros_amcl_pose,       ///< <ns>/amcl_pose: geometry_msgs/PoseWithCovarianceStamped (robot)
  ros_odom,            ///< <ns>/odom: nav_msgs/Odometry (robot)
  ros_tf,              ///< /tf: tf2_msgs/TFMessage (robot)
  ros_tf_static,       ///< /tf_static: TFMessage (robot reads: the lidar's mounting)
  ros_scan,            ///< <ns>/scan: sensor_msgs/LaserScan (robot reads)
  ros_goal_pose,       ///< <ns>/goal_pose: geometry_msgs/PoseStamped (robot reads)
  ros_initialpose,     ///< <ns>/initialpose: PoseWithCovarianceStamped (robot reads)
};

/// ROS 2 name of a topic ("/map", "/amr_a/pose"); `robot_id` is used for the per-robot topics
/// (pose, goal, status, scan, fleet, own_ticket_reply, plan) only, and is the namespace of
/// the ROS 2 face's topics (ros_*).
std::string ros_name(Topic topic, std::string_view robot_id = {});
/// DDS topic name under the ROS 2 mapping: "rt" + ROS name ("rt/map", "rt/amr_a/pose").
std::string dds_name(Topic topic, std::string_view robot_id = {});
/// [ROS name prefix] where the product's own /map and /<robot>/scan go while the ROS 2 face
/// is on (their names then carry the ROS 2 types): /amr/map, /amr/<robot>/scan.
inline constexpr std::string_view kMovedOwnTopicPrefix = "/amr";
/// True for the product's topics whose name the ROS 2 face takes (map, scan).
bool moved_by_ros2_face(Topic topic) noexcept;
/// As dds_name(), for a participant whose process has the ROS 2 face on (`ros2_face`): the
/// moved topics under kMovedOwnTopicPrefix ("rt/amr/map"), every other name unchanged.
std::string dds_name(Topic topic, std::string_view robot_id, bool ros2_face);
/// True for the ROS 2 face's topics (ros_*).
bool ros2_face_topic(Topic topic) noexcept;
/// The ROS 2 namespace as ros_name() takes it: `ns` without leading / trailing '/'
/// ("/amr_a" -> "amr_a", "/" -> "").
std::string namespace_path(std::string_view ns);
/// A robot id usable in a topic name: non-empty, [A-Za-z0-9_], not starting with a digit
/// (the ROS 2 name rules), so /<robot>/pose is a valid name.
bool valid_robot_id(std::string_view robot_id) noexcept;
/// True for the topics named after one robot (/<robot>/...).
bool per_robot(Topic topic) noexcept;

}  // namespace amr::comm
