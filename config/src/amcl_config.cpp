#include "amr/config/amcl_config.hpp"

#include "amr/config/yaml_reader.hpp"

namespace amr::config {

void read_section(MapReader& r, AmclConfig& c) {
  const Check non_negative = at_least(0.0);
  const Check probability = in_range(0.0, 1.0);
  r.field("alpha1", c.alpha1, non_negative)
      .field("alpha2", c.alpha2, non_negative)
      .field("alpha3", c.alpha3, non_negative)
      .field("alpha4", c.alpha4, non_negative)
      .field("alpha5", c.alpha5, non_negative)
      .field("min_particles", c.min_particles, greater_than(0))
      .field("max_particles", c.max_particles, greater_than(0))
      .field("pf_err", c.pf_err, strictly_between(0.0, 1.0))
      .field("pf_z", c.pf_z, strictly_between(0.0, 1.0))
      .field("z_hit", c.z_hit, probability)
      .field("z_rand", c.z_rand, probability)
      .field("z_short", c.z_short, probability)
      .field("z_max", c.z_max, probability)
      .field("lambda_short", c.lambda_short, greater_than(0.0))
      .field("sigma_hit", c.sigma_hit, greater_than(0.0))
      .field("laser_likelihood_max_dist", c.laser_likelihood_max_dist, greater_than(0.0))
      .field("laser_max_range", c.laser_max_range)
      .field("laser_min_range", c.laser_min_range)
      .field("max_beams", c.max_beams, at_least(2))
      .field("laser_model_type", c.laser_model_type,
             one_of({"likelihood_field", "likelihood_field_prob", "beam"}))
      .field("do_beamskip", c.do_beamskip)
      .field("beam_skip_distance", c.beam_skip_distance, greater_than(0.0))
      .field("beam_skip_threshold", c.beam_skip_threshold, probability)
      .field("beam_skip_error_threshold", c.beam_skip_error_threshold, probability)
      .field("resample_interval", c.resample_interval, at_least(1))
      .field("recovery_alpha_slow", c.recovery_alpha_slow, probability)
      .field("recovery_alpha_fast", c.recovery_alpha_fast, probability)
      .field("update_min_d", c.update_min_d, non_negative)
      .field("update_min_a", c.update_min_a, non_negative)
      .field("odom_jump_max_d", c.odom_jump_max_d, greater_than(0.0))
      .field("odom_jump_max_a", c.odom_jump_max_a, greater_than(0.0))
      .field("fleet_exclusion_margin", c.fleet_exclusion_margin, non_negative)
      .field("health_max_std_xy", c.health_max_std_xy, greater_than(0.0))
      .field("health_max_std_yaw", c.health_max_std_yaw, greater_than(0.0))
      .field("health_min_explained_fraction", c.health_min_explained_fraction, probability)
      .field("health_explained_distance", c.health_explained_distance, greater_than(0.0))
      .field("health_min_cluster_weight", c.health_min_cluster_weight, probability)
      .field("health_clear_updates", c.health_clear_updates, at_least(1));
  if (c.min_particles > c.max_particles) {
    r.report("min_particles", "expected at most max_particles (" + std::to_string(c.max_particles) +
                                  "), got " + std::to_string(c.min_particles));
  }
  r.finish();
}

}  // namespace amr::config
