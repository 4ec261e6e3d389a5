#include "ros2_masks.hpp"

#include <cmath>

#include "amr/core/cost_values.hpp"

namespace amr::comm {
namespace {

OccupancyTable make_keepout_table() {
  OccupancyTable t{};
  for (int v = 0; v < core::kInscribedCost; ++v) {
    t[static_cast<std::size_t>(v)] =
        static_cast<std::int8_t>(std::lround(100.0 * static_cast<double>(v) / 254.0));
  }
  t[core::kInscribedCost] = 100;
  t[core::kLethalCost] = 100;
  t[core::kUnknownCost] = -1;
  return t;
}

constexpr std::uint16_t kNoLane = 65535;
constexpr std::uint16_t kFullCircle = 36000;  ///< [0.01 deg]
/// [0.01 deg] one lane filter step: 3.6 deg.
constexpr std::uint32_t kLaneStep = 360;

}  // namespace

const OccupancyTable& keepout_translation() {
  static const OccupancyTable kTable = make_keepout_table();
  return kTable;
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
