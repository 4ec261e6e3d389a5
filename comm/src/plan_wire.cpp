#include "plan_wire.hpp"

#include <cmath>

#include "ros2_wire.hpp"

namespace amr::comm {

nav_msgs::msg::dds_::Path_ to_ros_path(const PlanSample& plan) {
  nav_msgs::msg::dds_::Path_ m;
  m.header().stamp(ros_time(plan.stamp_ns));
  m.header().frame_id(plan.frame_id);
  m.poses().resize(plan.poses.size());
  for (std::size_t i = 0; i < plan.poses.size(); ++i) {
    auto& out = m.poses()[i];
    out.header(m.header());
    out.pose(ros_pose(plan.poses[i]));
  }
  return m;
}

PlanSample from_ros_path(const nav_msgs::msg::dds_::Path_& path, const std::string& robot_id) {
  PlanSample p;
  p.robot_id = robot_id;
  p.stamp_ns = stamp_of(path.header().stamp());
  p.frame_id = path.header().frame_id();
  p.poses.reserve(path.poses().size());
  for (const auto& ps : path.poses()) {
    p.poses.push_back(pose_of(ps.pose()));
  }
  return p;
}

}  // namespace amr::comm
