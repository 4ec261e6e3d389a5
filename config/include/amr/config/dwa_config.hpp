#pragma once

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
  double sim_time = 1.7;               ///< [s]
  double sim_granularity = 0.025;      ///< [m] step along a simulated trajectory
  double controller_frequency = 10.0;  ///< [Hz]
  double xy_goal_tolerance = 0.25;     ///< [m]
  double yaw_goal_tolerance = 0.25;    ///< [rad]

  struct Critics {
    double obstacle_scale = 0.02;
    double path_distance_bias = 32.0;
    double path_align_scale = 32.0;
    double goal_distance_bias = 24.0;
    double goal_align_scale = 24.0;
    double oscillation_scale = 1.0;
    double prefer_forward_scale = 5.0;
    double rotate_to_goal_scale = 32.0;
  } critics;
};

void read_section(MapReader& reader, DwaConfig& config);

}  // namespace amr::config
