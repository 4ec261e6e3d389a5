#include "ros2_masks.hpp"

#include <cmath>

#include "amr/core/cost_values.hpp"

namespace amr::comm {
namespace {

constexpr std::uint16_t kNoLane = 65535;
constexpr std::uint16_t kFullCircle = 36000;  ///< [0.01 deg]
/// [0.01 deg] one lane filter step: 3.6 deg.
constexpr std::uint32_t kLaneStep = 360;

}  // namespace

const OccupancyTable& keepout_translation() {
  // The same scale as the static map's: forbidden 100, graded round(100 v / 254), unknown -1.
  return occupancy_translation();
}

std::int8_t lane_filter_value(std::uint16_t pixel) noexcept {
  if (pixel == kNoLane || pixel >= kFullCircle) {
    return -1;
  }
  // Integer rounding, half up (pixels are never negative): no float edge at the half steps.
  const std::uint32_t step = (static_cast<std::uint32_t>(pixel) + kLaneStep / 2) / kLaneStep;
  return static_cast<std::int8_t>(step % 100);
}

nav_msgs::msg::dds_::OccupancyGrid_ to_lane_filter_mask(const core::Grid<std::uint16_t>& lanes,
                                                        const std::string& frame_id,
                                                        std::int64_t stamp_ns) {
  nav_msgs::msg::dds_::OccupancyGrid_ out;
  out.header().stamp(ros_time(stamp_ns));
  out.header().frame_id(frame_id);
  auto& info = out.info();
  info.map_load_time(ros_time(stamp_ns));
  info.resolution(static_cast<float>(lanes.resolution_m()));
  info.width(static_cast<std::uint32_t>(lanes.width()));
  info.height(static_cast<std::uint32_t>(lanes.height()));
  info.origin(ros_pose(lanes.geometry().origin));
  auto& data = out.data();
  data.resize(lanes.size());
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    data[i] = lane_filter_value(lanes[i]);
  }
  return out;
}

nav2_msgs::msg::dds_::CostmapFilterInfo_ filter_info(std::uint8_t type,
                                                     const std::string& mask_topic, float base,
                                                     float multiplier, const std::string& frame_id,
                                                     std::int64_t stamp_ns) {
  nav2_msgs::msg::dds_::CostmapFilterInfo_ info;
  info.header().stamp(ros_time(stamp_ns));
  info.header().frame_id(frame_id);
  info.type(type);
  info.filter_mask_topic(mask_topic);
  info.base(base);
  info.multiplier(multiplier);
  return info;
}

}  // namespace amr::comm
