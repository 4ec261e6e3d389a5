#pragma once

#include <string>

namespace amr::config {

class MapReader;

/// Adaptive Monte Carlo localization. Names follow nav2_amcl so a Nav2 tuning carries over;
/// the defaults are tuned for a wheel-odometry differential-drive robot with a 2D lidar in a
/// warehouse (docs/localization.md "Defaults" says why each differs from nav2's). These
/// compiled-in defaults and the `amcl:` section of config/robot.yaml are identical
/// (test_localization_amcl_config checks every field).
struct AmclConfig {
  // Odometry noise: wheel odometry on a diff drive is good to ~1-2 % in distance and a few
  // percent in rotation (slip on turns); nav2's 0.2 everywhere spreads the cloud so much that
  // a long corridor or a rack hall lets it slide or split.
  double alpha1 = 0.05;  ///< rotation noise from rotation [rad^2 / rad^2]
  double alpha2 = 0.02;  ///< rotation noise from translation [rad^2 / m^2]
  double alpha3 = 0.02;  ///< translation noise from translation [m^2 / m^2]
  double alpha4 = 0.02;  ///< translation noise from rotation [m^2 / rad^2]
  double alpha5 = 0.2;   ///< omni only (kept for compatibility)
  int min_particles = 500;
  int max_particles = 2000;
  double pf_err = 0.05;
  double pf_z = 0.99;
  double z_hit = 0.5;
  double z_rand = 0.5;
  double z_short = 0.05;
  double z_max = 0.05;
  double lambda_short = 0.1;
  /// [m] lidar noise (1-3 cm) plus map quantization (5 cm cells); nav2's 0.2 blurs a rack
  /// face and a robot standing 0.3 m in front of it into one.
  double sigma_hit = 0.1;
  double laser_likelihood_max_dist = 2.0;  ///< [m]
  double laser_max_range = 100.0;          ///< [m]; -1 = use the scan's
  double laser_min_range = -1.0;           ///< [m]; -1 = use the scan's
  int max_beams = 60;
  /// likelihood_field | likelihood_field_prob | beam. The product (prob) model: nav2's flat
  /// likelihood_field cannot pull a spread cloud back (docs/localization.md).
  std::string laser_model_type = "likelihood_field_prob";
  // Beam skipping (nav2 names; likelihood_field_prob only): pallets, people and carts that
  // the map does not hold.
  bool do_beamskip = true;
  double beam_skip_distance = 0.5;         ///< [m]
  double beam_skip_threshold = 0.3;        ///< [0..1] share of particles that must explain a beam
  double beam_skip_error_threshold = 0.9;  ///< [0..1] skipping this share or more: use all
  int resample_interval = 1;
  /// Random injection off: in a symmetric warehouse injected particles find the twins and
  /// the filter jumps; relocalize with an initial pose or global_localization instead.
  double recovery_alpha_slow = 0.0;
  double recovery_alpha_fast = 0.0;
  double update_min_d = 0.25;  ///< [m]
  double update_min_a = 0.2;   ///< [rad]
  // Not in nav2_amcl: odometry that steps further than this between two consecutive updates
  // (a driver restart, a reset of the odom frame) is treated as a reset, not as motion.
  double odom_jump_max_d = 1.0;  ///< [m]
  double odom_jump_max_a = 1.0;  ///< [rad]
  // Not in nav2_amcl: beams through another robot's disc (from /multi_robot, at the scan's
  // time) are dropped before weighting; the disc is grown by this for pose and timing error.
  double fleet_exclusion_margin = 0.1;  ///< [m]
  // Not in nav2_amcl: the health signal (LocalizationHealth). "uncertain" when any of these
  // is violated; it clears after health_clear_updates good updates in a row.
  double health_max_std_xy = 0.15;             ///< [m] sqrt of the larger of cov_xx, cov_yy
  double health_max_std_yaw = 0.1;             ///< [rad] sqrt(cov_yaw)
  double health_min_explained_fraction = 0.8;  ///< [0..1] of the weighed beams
  double health_explained_distance = 0.15;     ///< [m] a beam ending this close to the map
                                               ///< at the estimate is "explained"
  double health_min_cluster_weight = 0.5;      ///< [0..1] share of the best hypothesis
  int health_clear_updates = 3;

  bool operator==(const AmclConfig&) const = default;
};

void read_section(MapReader& reader, AmclConfig& config);

}  // namespace amr::config
