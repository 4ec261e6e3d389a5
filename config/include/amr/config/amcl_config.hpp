#pragma once

#include <string>

namespace amr::config {

class MapReader;

/// Adaptive Monte Carlo localization. Names and defaults follow nav2_amcl so a Nav2 tuning
/// carries over unchanged.
struct AmclConfig {
  double alpha1 = 0.2;  ///< rotation noise from rotation
  double alpha2 = 0.2;  ///< rotation noise from translation
  double alpha3 = 0.2;  ///< translation noise from translation
  double alpha4 = 0.2;  ///< translation noise from rotation
  double alpha5 = 0.2;  ///< omni only (kept for compatibility)
  int min_particles = 500;
  int max_particles = 2000;
  double pf_err = 0.05;
  double pf_z = 0.99;
  double z_hit = 0.5;
  double z_rand = 0.5;
  double z_short = 0.05;
  double z_max = 0.05;
  double lambda_short = 0.1;
  double sigma_hit = 0.2;                  ///< [m]
  double laser_likelihood_max_dist = 2.0;  ///< [m]
  double laser_max_range = 100.0;          ///< [m]; -1 = use the scan's
  double laser_min_range = -1.0;           ///< [m]; -1 = use the scan's
  int max_beams = 60;
  /// likelihood_field | likelihood_field_prob | beam. The product model: nav2's flat
  /// `likelihood_field` cannot pull a spread cloud back (docs/localization.md).
  std::string laser_model_type = "likelihood_field_prob";
  int resample_interval = 1;
  double recovery_alpha_slow = 0.0;
  double recovery_alpha_fast = 0.0;
  double update_min_d = 0.25;  ///< [m]
  double update_min_a = 0.2;   ///< [rad]
  // Not in nav2_amcl: odometry that steps further than this between two consecutive updates
  // (a driver restart, a reset of the odom frame) is treated as a reset, not as motion.
  double odom_jump_max_d = 1.0;  ///< [m]
  double odom_jump_max_a = 1.0;  ///< [rad]
  bool operator==(const AmclConfig&) const = default;
};

void read_section(MapReader& reader, AmclConfig& config);

}  // namespace amr::config
