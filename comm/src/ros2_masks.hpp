#pragma once
// The traffic server's masks as Nav2 costmap filters read them: an OccupancyGrid mask plus a
// nav2_msgs/CostmapFilterInfo naming it. Pure functions; converting allocates (start-up and
// mask reloads only).
#include <cstdint>
#include <string>

#include "amr/core/grid.hpp"
#include "amr/msg/ros2_msgs.h"
#include "ros2_wire.hpp"

namespace amr::comm {

/// CostmapFilterInfo.type of Nav2's KeepoutFilter (nav2_costmap_2d/cost_values.hpp).
inline constexpr std::uint8_t kKeepoutFilterType = 0;
/// CostmapFilterInfo.type of our lane mask. Nav2 knows 0 (keepout), 1 and 2 (speed), 3
/// (binary): 100 is none of them, so Nav2's SpeedFilter and BinaryFilter refuse it. Its
/// KeepoutFilter does not look at the type (it only warns about base and multiplier): pointed
/// at /lane_filter_info it would read directions as costs, so a site must not do that.
inline constexpr std::uint8_t kLaneFilterType = 100;
/// [deg per cell value] lane mask: direction = base + multiplier * cell (0..99 -> 0..356.4).
inline constexpr float kLaneFilterMultiplierDeg = 3.6F;

/// Prohibition mask costs (costmap::ProhibitionLayer: 0 free, 1..252 graded, 253 and 254
/// forbidden, 255 unknown = no effect) as KeepoutFilter mask values: forbidden -> 100, free
/// -> 0, graded -> round(100 v / 254) (KeepoutFilter scales p back by 254 / 100), unknown ->
/// -1, which KeepoutFilter skips just as our layer lets the cell cost nothing.
const OccupancyTable& keepout_translation();

/// One lane mask pixel (hundredths of a degree, 0..35999, counter-clockwise from +x) as a
/// lane filter cell: round(deg / 3.6) mod 100 (35999 wraps to 0); 65535 (no lane) and values
/// a valid mask never has (36000..65534) -> -1.
std::int8_t lane_filter_value(std::uint16_t pixel) noexcept;

/// The lane mask as /lane_filter_mask in `frame_id` (geometry as the mask's YAML).
nav_msgs::msg::dds_::OccupancyGrid_ to_lane_filter_mask(const core::Grid<std::uint16_t>& lanes,
                                                        const std::string& frame_id,
                                                        std::int64_t stamp_ns);

/// A CostmapFilterInfo for the mask on `mask_topic` (its ROS 2 name: "/keepout_filter_mask").
nav2_msgs::msg::dds_::CostmapFilterInfo_ filter_info(std::uint8_t type,
                                                     const std::string& mask_topic, float base,
                                                     float multiplier, const std::string& frame_id,
                                                     std::int64_t stamp_ns);

}  // namespace amr::comm
