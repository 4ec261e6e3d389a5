#include "amr/config/control_config.hpp"

#include "amr/config/yaml_reader.hpp"

namespace amr::config {

void read_section(MapReader& r, ControlConfig& c) {
  r.field("rate_hz", c.rate_hz, in_range(1.0, 1000.0))
      .field("rt_priority", c.rt_priority, in_range(1, 99))
      .field("cpu_affinity", c.cpu_affinity, at_least(-1))
      .field("lock_memory", c.lock_memory)
      .field("cmd_timeout_s", c.cmd_timeout_s, greater_than(0.0))
      .field("tpdo_miss_limit", c.tpdo_miss_limit, in_range(1, 1000))
      .field("max_vel_x", c.max_vel_x, at_least(0.0))
      .field("min_vel_x", c.min_vel_x)
      .field("max_vel_theta", c.max_vel_theta, at_least(0.0))
      .field("acc_lim_x", c.acc_lim_x, greater_than(0.0))
      .field("decel_lim_x", c.decel_lim_x, greater_than(0.0))
      .field("acc_lim_theta", c.acc_lim_theta, greater_than(0.0))
      .field("decel_lim_theta", c.decel_lim_theta, greater_than(0.0))
      .field("jerk_lim_x", c.jerk_lim_x, at_least(0.0));
  if (c.min_vel_x > c.max_vel_x) {
    r.report("min_vel_x", "expected a number <= max_vel_x (" + std::to_string(c.max_vel_x) +
                              "), got " + std::to_string(c.min_vel_x));
  }
  r.finish();
}

}  // namespace amr::config
