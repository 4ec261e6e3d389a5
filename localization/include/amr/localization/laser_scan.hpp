#pragma once

#include <cstddef>
#include <vector>

#include "amr/core/pose.hpp"

namespace amr::localization {

/// One 2D lidar sweep, laid out like sensor_msgs/LaserScan (REP 117 for special values).
///
/// Beam i has bearing angle_min + i * angle_increment [rad] in the sensor frame. A range that
/// is NaN (no measurement), +inf (no return), below range_min or at/above range_max carries no
/// hit; AMCL skips it in the likelihood-field model (as nav2_amcl does).
struct LaserScan {
  std::vector<double> ranges;    ///< [m]
  double angle_min = 0.0;        ///< [rad] bearing of ranges[0]
  double angle_increment = 0.0;  ///< [rad] between consecutive beams (negative: clockwise)
  double range_min = 0.0;        ///< [m]
  double range_max = 0.0;        ///< [m]
  core::Pose2 sensor_pose{};     ///< [m, m, rad] the sensor's mounting pose on the robot base

  double bearing(std::size_t i) const noexcept {
    return angle_min + static_cast<double>(i) * angle_increment;
  }
};

}  // namespace amr::localization
