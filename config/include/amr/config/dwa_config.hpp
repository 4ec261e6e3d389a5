#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "amr/core/result.hpp"

namespace amr::config {

class MapReader;

/// DWA local planner. Names follow Nav2 DWB / ROS dwa_local_planner so tunings carry over.
struct DwaConfig {
  double max_vel_x = 0.5;        ///< [m/s]
  double min_vel_x = 0.0;        ///< [m/s]
  double max_vel_theta = 1.0;    ///< [rad/s]
  double min_speed_theta = 0.0;  ///< [rad/s]
  double acc_lim_x = 2.5;        ///< [m/s^2]
  double decel_lim_x = 2.5;      ///< [m/s^2], magnitude
  double acc_lim_theta = 3.2;    ///< [rad/s^2]
  double decel_lim_theta = 3.2;  ///< [rad/s^2], magnitude
  int vx_samples = 20;
  int vth_samples = 20;
  double sim_time = 1.7;                 ///< [s]
  double sim_granularity = 0.025;        ///< [m] step along a simulated trajectory
  double angular_sim_granularity = 0.1;  ///< [rad] step of heading along a trajectory
  double controller_frequency = 10.0;    ///< [Hz]
  double xy_goal_tolerance = 0.25;       ///< [m]
  double yaw_goal_tolerance = 0.25;      ///< [rad]
  /// Below this |v| [m/s] the robot counts as stopped (rotate-to-goal, min_speed_theta).
  double trans_stopped_velocity = 0.05;
  /// Path / goal alignment are scored at a point this far [m] ahead of a trajectory's end.
  double forward_point_distance = 0.325;
  /// The oscillation critic forgets the last motion direction after the robot moved this far
  /// [m] or turned this much [rad].
  double oscillation_reset_dist = 0.05;
  /// The local goal is the plan pose this far [m] along the plan ahead of the robot (or the
  /// last one inside the local costmap), as Nav2 DWB's forward_prune_distance.
  double forward_prune_distance = 2.0;
  double oscillation_reset_angle = 0.2;

  struct Critics {
    double obstacle_scale = 0.02;
    double path_distance_bias = 32.0;
    double path_align_scale = 32.0;
    double goal_distance_bias = 24.0;
    double goal_align_scale = 24.0;
    double oscillation_scale = 1.0;
    double prefer_forward_scale = 5.0;
    double rotate_to_goal_scale = 32.0;
    bool operator==(const Critics&) const = default;
  } critics;
  bool operator==(const DwaConfig&) const = default;
};

/// Reads the `dwa` keys (robot.yaml's section, or a whole config/dwa.yaml). Cross-field
/// checks: min_vel_x <= max_vel_x, min_speed_theta <= max_vel_theta.
void read_section(MapReader& reader, DwaConfig& config);

/// Loads a DWA parameter file: the dwa section's keys at the top level, or the same under a
/// single top-level `dwa:` key (a section copied out of robot.yaml). Throws ConfigError listing
/// every problem (file, key, expected, got).
DwaConfig load_dwa_file(const std::filesystem::path& path);

/// The same for reload paths: a bad file is an Error and the caller keeps its running values.
core::Result<DwaConfig> try_load_dwa_file(const std::filesystem::path& path);

/// The DWA keys as YAML text in config/dwa.yaml's layout (critics in their own section), so
/// a tuned set can be written out and read back by load_dwa_file unchanged.
std::string to_yaml_text(const DwaConfig& config);

/// One parameter to change: a DWA key (a critic by its bare name, e.g. path_distance_bias, or
/// as critics.path_distance_bias) and its value as YAML scalar text.
struct DwaOverride {
  std::string key;
  std::string value;
};

/// `base` with `overrides` applied and validated exactly like a file (types, ranges,
/// min <= max). An unknown key or a bad value is an Error naming `origin`, the key and what
/// was expected; nothing is applied then.
core::Result<DwaConfig> with_overrides(const DwaConfig& base,
                                       const std::vector<DwaOverride>& overrides,
                                       const std::string& origin);

}  // namespace amr::config
