#include "ros2_wire.hpp"

#include <cmath>

namespace amr::comm {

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

geometry_msgs::msg::dds_::Pose_ ros_pose(const core::Pose2& pose) {
  geometry_msgs::msg::dds_::Pose_ p;
  p.position().x(pose.x);
  p.position().y(pose.y);
  p.orientation().z(std::sin(pose.yaw / 2.0));
  p.orientation().w(std::cos(pose.yaw / 2.0));
  return p;
}

double yaw_of(const geometry_msgs::msg::dds_::Quaternion_& q) {
  // w^2 + x^2 - y^2 - z^2 rather than 1 - 2 (y^2 + z^2): right for a quaternion that is not of
  // unit length too (`ros2 topic pub ... orientation: {z: 1, w: 1}` is 90 degrees).
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()),
                    q.w() * q.w() + q.x() * q.x() - q.y() * q.y() - q.z() * q.z());
}

core::Pose2 pose_of(const geometry_msgs::msg::dds_::Pose_& pose) {
  return {pose.position().x(), pose.position().y(), yaw_of(pose.orientation())};
}

namespace {

OccupancyTable make_nav2_table() {
  OccupancyTable t{};
  t[0] = 0;
  for (int v = 1; v < 253; ++v) {
    t[static_cast<std::size_t>(v)] = static_cast<std::int8_t>(1 + (97 * (v - 1)) / 251);
  }
  t[253] = 99;
  t[254] = 100;
  t[255] = -1;
  return t;
}

OccupancyTable make_occupancy_table() {
  OccupancyTable t{};
  for (int v = 0; v < 253; ++v) {
    t[static_cast<std::size_t>(v)] =
        static_cast<std::int8_t>(std::lround(100.0 * static_cast<double>(v) / 254.0));
  }
  t[253] = 100;
  t[254] = 100;
  t[255] = -1;
  return t;
}

}  // namespace

const OccupancyTable& nav2_cost_translation() {
  static const OccupancyTable kTable = make_nav2_table();
  return kTable;
}

const OccupancyTable& occupancy_translation() {
  static const OccupancyTable kTable = make_occupancy_table();
  return kTable;
}

void to_occupancy_grid(const core::Grid<std::uint8_t>& grid, const OccupancyTable& table,
                       const std::string& frame_id, std::int64_t stamp_ns,
                       nav_msgs::msg::dds_::OccupancyGrid_& out) {
  out.header().stamp(ros_time(stamp_ns));
  out.header().frame_id(frame_id);
  auto& info = out.info();
  info.map_load_time(ros_time(stamp_ns));
  info.resolution(static_cast<float>(grid.resolution_m()));
  info.width(static_cast<std::uint32_t>(grid.width()));
  info.height(static_cast<std::uint32_t>(grid.height()));
  info.origin(ros_pose(grid.geometry().origin));
  auto& data = out.data();
  data.resize(grid.size());
  const std::uint8_t* cells = grid.data();
  for (std::size_t i = 0; i < grid.size(); ++i) {
    data[i] = table[cells[i]];
  }
}

nav_msgs::msg::dds_::OccupancyGrid_ to_occupancy_grid(const core::Grid<std::uint8_t>& grid,
                                                      const OccupancyTable& table,
                                                      const std::string& frame_id,
                                                      std::int64_t stamp_ns) {
  nav_msgs::msg::dds_::OccupancyGrid_ out;
  to_occupancy_grid(grid, table, frame_id, stamp_ns, out);
  return out;
}

core::GridGeometry geometry_of(const nav_msgs::msg::dds_::MapMetaData_& info) {
  core::GridGeometry g;
  g.width = static_cast<int>(info.width());
  g.height = static_cast<int>(info.height());
  g.resolution_m = info.resolution();
  g.origin = pose_of(info.origin());
  return g;
}

}  // namespace amr::comm
