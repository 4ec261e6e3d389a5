#include "amr/comm/topics.hpp"

namespace amr::comm {
namespace {

std::string robot_topic(std::string_view robot_id, std::string_view leaf) {
  std::string name;
  name.reserve(robot_id.size() + leaf.size() + 1);
  name.append("/").append(robot_id).append(leaf);
  return name;
}

/// "/<ns>/<leaf>", or "/<leaf>" at the root.
std::string in_namespace(std::string_view ns, std::string_view leaf) {
  std::string name;
  name.reserve(ns.size() + leaf.size() + 2);
  if (!ns.empty()) {
    name.append("/").append(ns);
  }
  name.append("/").append(leaf);
  return name;
}

}  // namespace

std::string ros_name(Topic topic, std::string_view robot_id) {
  switch (topic) {
    case Topic::map:
      return "/map";
    case Topic::prohibition_mask:
      return "/prohibition_mask";
    case Topic::lane_mask:
      return "/lane_mask";
    case Topic::regions:
      return "/regions";
    case Topic::pose:
      return robot_topic(robot_id, "/pose");
    case Topic::goal:
      return robot_topic(robot_id, "/goal");
    case Topic::status:
      return robot_topic(robot_id, "/status");
    case Topic::scan:
      return robot_topic(robot_id, "/scan");
    case Topic::fleet:
      return robot_topic(robot_id, "/fleet");
    case Topic::own_ticket_reply:
      return robot_topic(robot_id, "/ticket_reply");
    case Topic::plan:
      return robot_topic(robot_id, "/plan");
    case Topic::multi_robot:
      return "/multi_robot";
    case Topic::ticket:
      return "/ticket";
    case Topic::ticket_reply:
      return "/ticket_reply";
    case Topic::region_state:
      return "/region_state";
    case Topic::ros_map:
      return in_namespace(robot_id, "map");
    case Topic::ros_keepout_mask:
      return in_namespace(robot_id, "keepout_filter_mask");
    case Topic::ros_keepout_info:
      return in_namespace(robot_id, "keepout_filter_info");
    case Topic::ros_lane_mask:
      return in_namespace(robot_id, "lane_filter_mask");
    case Topic::ros_lane_info:
      return in_namespace(robot_id, "lane_filter_info");
    case Topic::ros_regions:
      return in_namespace(robot_id, "traffic/regions");
    case Topic::ros_local_costmap:
      return in_namespace(robot_id, "local_costmap/costmap");
    case Topic::ros_global_costmap:
      return in_namespace(robot_id, "global_costmap/costmap");
    case Topic::ros_amcl_pose:
      return in_namespace(robot_id, "amcl_pose");
    case Topic::ros_odom:
      return in_namespace(robot_id, "odom");
    case Topic::ros_tf:
      return "/tf";
    case Topic::ros_tf_static:
      return "/tf_static";
    case Topic::ros_scan:
      return in_namespace(robot_id, "scan");
    case Topic::ros_goal_pose:
      return in_namespace(robot_id, "goal_pose");
    case Topic::ros_initialpose:
      return in_namespace(robot_id, "initialpose");
  }
  return "/unknown";
}

std::string dds_name(Topic topic, std::string_view robot_id) {
  std::string name = "rt";
  name.append(ros_name(topic, robot_id));
  return name;
}

bool moved_by_ros2_face(Topic topic) noexcept {
  return topic == Topic::map || topic == Topic::scan;
}

std::string dds_name(Topic topic, std::string_view robot_id, bool ros2_face) {
  std::string name = "rt";
  if (ros2_face && moved_by_ros2_face(topic)) {
    name.append(kMovedOwnTopicPrefix);
  }
  name.append(ros_name(topic, robot_id));
  return name;
}

bool ros2_face_topic(Topic topic) noexcept {
  return topic >= Topic::ros_map;
}

std::string namespace_path(std::string_view ns) {
  while (!ns.empty() && ns.front() == '/') {
    ns.remove_prefix(1);
  }
  while (!ns.empty() && ns.back() == '/') {
    ns.remove_suffix(1);
  }
  return std::string(ns);
}

bool valid_robot_id(std::string_view id) noexcept {
  if (id.empty() || (id[0] >= '0' && id[0] <= '9')) {
    return false;
  }
  for (const char c : id) {
    const bool ok =
        (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) {
      return false;
    }
  }
  return true;
}

}  // namespace amr::comm

namespace amr::comm {

bool per_robot(Topic topic) noexcept {
  switch (topic) {
    case Topic::pose:
    case Topic::goal:
    case Topic::status:
    case Topic::scan:
    case Topic::fleet:
    case Topic::own_ticket_reply:
    case Topic::plan:
    // The ROS 2 face's robot topics, in the robot's default namespace (/<robot>/odom).
    case Topic::ros_local_costmap:
    case Topic::ros_global_costmap:
    case Topic::ros_amcl_pose:
    case Topic::ros_odom:
    case Topic::ros_scan:
    case Topic::ros_goal_pose:
    case Topic::ros_initialpose:
      return true;
    default:
      return false;
  }
}

}  // namespace amr::comm
