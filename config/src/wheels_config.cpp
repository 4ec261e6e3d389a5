#include "amr/config/wheels_config.hpp"

#include "amr/config/yaml_reader.hpp"

namespace amr::config {

void read_section(MapReader& r, WheelsConfig& c) {
  r.field("radius_m", c.radius_m, greater_than(0.0))
      .field("track_width_m", c.track_width_m, greater_than(0.0))
      .field("gear_ratio", c.gear_ratio, greater_than(0.0))
      .field("encoder_counts_per_rev", c.encoder_counts_per_rev, greater_than(0))
      .field("velocity_unit", c.velocity_unit, one_of({"rpm", "0.1rpm", "counts_per_s"}))
      .field("max_wheel_speed_rad_s", c.max_wheel_speed_rad_s, greater_than(0.0))
      .field("left_inverted", c.left_inverted)
      .field("right_inverted", c.right_inverted);
  r.finish();
}

}  // namespace amr::config
