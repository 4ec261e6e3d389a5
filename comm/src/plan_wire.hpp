#pragma once
// /<robot>/plan on the wire: nav_msgs/Path exactly as ROS 2 tools (rviz2, ros2 topic echo)
// read it, converted from and to the product's PlanSample.
#include "amr/comm/robot_ops.hpp"
#include "amr/msg/ros2_msgs.h"

namespace amr::comm {

nav_msgs::msg::dds_::Path_ to_ros_path(const PlanSample& plan);
/// `robot_id` is the topic's robot (a Path carries no robot id). Planar: yaw from the
/// orientation quaternion, z ignored.
PlanSample from_ros_path(const nav_msgs::msg::dds_::Path_& path, const std::string& robot_id);

}  // namespace amr::comm
