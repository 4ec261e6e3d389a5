#pragma once
// The building blocks of the ROS 2 face's messages (ros2_msgs.idl): stamps, planar poses as
// quaternions, and grids as nav_msgs/OccupancyGrid with the value translations ROS 2 tools
// expect. Converting a grid allocates (the message's sequence): never on the control loop.
#include <array>
#include <cstdint>
#include <string>

#include "amr/core/grid.hpp"
#include "amr/core/pose.hpp"
#include "amr/msg/ros2_msgs.h"

namespace amr::comm {

/// builtin_interfaces/Time of a CLOCK_REALTIME stamp (negative stamps: 0).
builtin_interfaces::msg::dds_::Time_ ros_time(std::int64_t stamp_ns);
/// [ns] the stamp of a builtin_interfaces/Time.
std::int64_t stamp_of(const builtin_interfaces::msg::dds_::Time_& t);

/// The planar pose (x, y, yaw about +z) as geometry_msgs/Pose.
geometry_msgs::msg::dds_::Pose_ ros_pose(const core::Pose2& pose);
/// Yaw of a quaternion (rotation about +z; roll and pitch ignored).
double yaw_of(const geometry_msgs::msg::dds_::Quaternion_& q);
/// The planar pose of a geometry_msgs/Pose (z ignored).
core::Pose2 pose_of(const geometry_msgs::msg::dds_::Pose_& pose);

/// One OccupancyGrid value (int8) per 8-bit cell value.
using OccupancyTable = std::array<std::int8_t, 256>;

/// Nav2's costmap translation (nav2_costmap_2d Costmap2DPublisher): 0 -> 0, 1..252 ->
/// 1 + 97 (v - 1) / 251, 253 (inscribed) -> 99, 254 (lethal) -> 100, 255 (unknown) -> -1.
const OccupancyTable& nav2_cost_translation();
/// A static map or keep-out mask as map_server publishes it, the inverse of Nav2's static
/// layer: 0 -> 0, 1..252 -> round(100 v / 254), 253 and 254 -> 100, 255 (unknown) -> -1.
const OccupancyTable& occupancy_translation();

/// `grid` as nav_msgs/OccupancyGrid in `frame_id`, each cell through `table`.
nav_msgs::msg::dds_::OccupancyGrid_ to_occupancy_grid(const core::Grid<std::uint8_t>& grid,
                                                      const OccupancyTable& table,
                                                      const std::string& frame_id,
                                                      std::int64_t stamp_ns);
/// Fills `out` (its sequence reused: no allocation once it has the grid's size).
void to_occupancy_grid(const core::Grid<std::uint8_t>& grid, const OccupancyTable& table,
                       const std::string& frame_id, std::int64_t stamp_ns,
                       nav_msgs::msg::dds_::OccupancyGrid_& out);
/// The grid geometry of an OccupancyGrid's info (origin yaw from its quaternion).
core::GridGeometry geometry_of(const nav_msgs::msg::dds_::MapMetaData_& info);

}  // namespace amr::comm
