#pragma once

#include <cstddef>
#include <span>

#include "amr/core/pose.hpp"
#include "amr/localization/beam_selection.hpp"

namespace amr::localization {

/// Another robot as the lidar sees it: a disc in the map frame at the scan's time.
struct RobotDisc {
  core::Vec2 center{};    ///< [m] map frame
  double radius_m = 0.0;  ///< [m] its footprint radius (as announced on /multi_robot)
};

/// Drops the beams whose ray (from the sensor to the end point, or to range_max for a
/// max-range beam) passes within `radius_m + margin_m` of another robot's centre: such a beam
/// measures that robot, not the map, and would pull the estimate towards a wall where the
/// robot stands. Done once per scan at `robot_pose` (the filter's predicted pose), not per
/// particle: 60 beams x 8 robots of segment tests, against 60 x 2000 field reads per update.
/// A disc that contains the robot itself (its own entry, a stale ghost) is ignored. Returns
/// the number of beams dropped. Real-time safe: no allocation.
std::size_t exclude_fleet_beams(BeamSelection& beams, const core::Pose2& robot_pose,
                                const core::Pose2& sensor_mount, std::span<const RobotDisc> others,
                                double margin_m) noexcept;

/// True when the segment a-b passes within `radius_m` of `center`.
bool segment_within(core::Vec2 a, core::Vec2 b, core::Vec2 center, double radius_m) noexcept;

}  // namespace amr::localization
