#pragma once

#include <span>
#include <vector>

#include "amr/core/pose.hpp"
#include "amr/localization/laser_scan.hpp"
#include "amr/localization/map_convention.hpp"

namespace amr::localization {

/// What stops a ray besides occupied cells (is_occupied()).
struct RayCastOptions {
  bool unknown_blocks = false;  ///< 255 cells stop the ray (a real wall behind unexplored space)
  bool outside_blocks = false;  ///< leaving the grid counts as a hit at the border
};

/// Distance [m] from `origin` (world) along `angle_rad` (world) to the first blocking cell, or
/// +inf when none lies within `max_range_m` (REP 117 "no return"). Exact cell traversal
/// (Amanatides-Woo), so the range is where the ray enters the cell; an origin inside an
/// occupied cell gives 0. Origins outside the grid are clipped to where the ray enters it.
/// Allocation-free and reentrant: the simulator's lidar and the beam model share it.
double cast_ray(const OccupancyGrid& grid, core::Vec2 origin, double angle_rad, double max_range_m,
                const RayCastOptions& options = {}) noexcept;

/// One range per bearing: bearings [rad] are relative to `sensor_pose` (world). Writes
/// min(angles.size(), ranges_out.size()) ranges [m]; +inf where nothing was hit.
void cast_scan(const OccupancyGrid& grid, const core::Pose2& sensor_pose,
               std::span<const double> angles, double max_range_m, std::span<double> ranges_out,
               const RayCastOptions& options = {}) noexcept;

/// The same, returning a new vector (allocates; for set-up and tests).
std::vector<double> cast_scan(const OccupancyGrid& grid, const core::Pose2& sensor_pose,
                              std::span<const double> angles, double max_range_m,
                              const RayCastOptions& options = {});

/// Fills `scan.ranges` (resized to `beam_count`) for a robot standing at `robot_pose` (world),
/// using the scan's own bearings, range_max and mounting pose. For the simulator's lidar.
void cast_scan(const OccupancyGrid& grid, const core::Pose2& robot_pose, std::size_t beam_count,
               LaserScan& scan, const RayCastOptions& options = {});

}  // namespace amr::localization
