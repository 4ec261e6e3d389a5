#pragma once

namespace amr::config {

class MapReader;

/// The fixed-rate control loop and the body-twist limits it enforces.
struct ControlConfig {
  double rate_hz = 100.0;        ///< loop rate [Hz], 1..1000
  int rt_priority = 80;          ///< SCHED_FIFO priority where permitted, 1..99
  int cpu_affinity = -1;         ///< CPU to pin the loop to; -1 = no pinning
  bool lock_memory = true;       ///< mlockall where permitted
  double cmd_timeout_s = 0.5;    ///< older commands ramp to zero at the deceleration limit [s]
  int tpdo_miss_limit = 3;       ///< cycles without a module's TPDO before a controlled stop
  double max_vel_x = 1.0;        ///< [m/s]
  double min_vel_x = -0.3;       ///< [m/s] (negative: reversing allowed)
  double max_vel_theta = 1.5;    ///< [rad/s], symmetric
  double acc_lim_x = 1.0;        ///< [m/s^2]
  double decel_lim_x = 1.5;      ///< [m/s^2], magnitude
  double acc_lim_theta = 3.0;    ///< [rad/s^2]
  double decel_lim_theta = 4.0;  ///< [rad/s^2], magnitude
  double jerk_lim_x = 0.0;       ///< [m/s^3]; 0 = no jerk limit
  bool operator==(const ControlConfig&) const = default;
};

void read_section(MapReader& reader, ControlConfig& config);

}  // namespace amr::config
