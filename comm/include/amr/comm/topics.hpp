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
};

/// ROS 2 name of a topic ("/map", "/amr_a/pose"); `robot_id` is used for the per-robot topics
/// (pose, goal, status, scan, fleet, own_ticket_reply, plan) only.
std::string ros_name(Topic topic, std::string_view robot_id = {});
/// DDS topic name under the ROS 2 mapping: "rt" + ROS name ("rt/map", "rt/amr_a/pose").
std::string dds_name(Topic topic, std::string_view robot_id = {});
/// A robot id usable in a topic name: non-empty, [A-Za-z0-9_], not starting with a digit
/// (the ROS 2 name rules), so /<robot>/pose is a valid name.
bool valid_robot_id(std::string_view robot_id) noexcept;
/// True for the topics named after one robot (/<robot>/...).
bool per_robot(Topic topic) noexcept;

}  // namespace amr::comm
