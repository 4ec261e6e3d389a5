#include "plan_wire.hpp"

#include <cmath>

namespace amr::comm {
namespace {

builtin_interfaces::msg::dds_::Time_ ros_time(std::int64_t stamp_ns) {
  builtin_interfaces::msg::dds_::Time_ t;
  const std::int64_t ns = stamp_ns < 0 ? 0 : stamp_ns;
  t.sec(static_cast<std::int32_t>(ns / 1'000'000'000));
  t.nanosec(static_cast<std::uint32_t>(ns % 1'000'000'000));
  return t;
}

std::int64_t stamp_of(const builtin_interfaces::msg::dds_::Time_& t) {
  return static_cast<std::int64_t>(t.sec()) * 1'000'000'000 +
         static_cast<std::int64_t>(t.nanosec());
}

}  // namespace

nav_msgs::msg::dds_::Path_ to_ros_path(const PlanSample& plan) {
  nav_msgs::msg::dds_::Path_ m;
  m.header().stamp(ros_time(plan.stamp_ns));
  m.header().frame_id(plan.frame_id);
  m.poses().resize(plan.poses.size());
  for (std::size_t i = 0; i < plan.poses.size(); ++i) {
    auto& out = m.poses()[i];
    out.header(m.header());
    out.pose().position().x(plan.poses[i].x);
    out.pose().position().y(plan.poses[i].y);
    out.pose().orientation().z(std::sin(plan.poses[i].yaw / 2.0));
    out.pose().orientation().w(std::cos(plan.poses[i].yaw / 2.0));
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
    const auto& q = ps.pose().orientation();
    const double yaw = std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()),
                                  1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
    p.poses.push_back({ps.pose().position().x(), ps.pose().position().y(), yaw});
  }
  return p;
}

}  // namespace amr::comm
