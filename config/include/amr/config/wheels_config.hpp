#pragma once

#include <string>

namespace amr::config {

class MapReader;

/// Differential-drive geometry and the wheel modules' units.
struct WheelsConfig {
  double radius_m = 0.08;             ///< wheel radius [m]
  double track_width_m = 0.45;        ///< distance between the wheel contact points [m]
  double gear_ratio = 20.0;           ///< motor revolutions per wheel revolution
  int encoder_counts_per_rev = 4096;  ///< counts per *motor* revolution (0x6064 unit)
  /// Unit of 0x60FF / 0x606C: "rpm" (motor rpm), "0.1rpm" or "counts_per_s".
  std::string velocity_unit = "rpm";
  double max_wheel_speed_rad_s = 20.0;  ///< wheel speed limit [rad/s]; commands keep curvature
  bool left_inverted = false;           ///< mirror-mounted module: positive motor turns backwards
  bool right_inverted = true;
  bool operator==(const WheelsConfig&) const = default;
};

void read_section(MapReader& reader, WheelsConfig& config);

}  // namespace amr::config
