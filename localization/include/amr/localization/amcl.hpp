#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "amr/config/amcl_config.hpp"
#include "amr/core/pose.hpp"
#include "amr/core/result.hpp"
#include "amr/localization/beam_model.hpp"
#include "amr/localization/beam_selection.hpp"
#include "amr/localization/fleet_exclusion.hpp"
#include "amr/localization/laser_scan.hpp"
#include "amr/localization/likelihood_field.hpp"
#include "amr/localization/localization_health.hpp"
#include "amr/localization/map_convention.hpp"
#include "amr/localization/motion_model.hpp"
#include "amr/localization/particle.hpp"
#include "amr/localization/pose_histogram.hpp"
#include "amr/localization/random.hpp"

namespace amr::localization {

/// The filter's answer: the weighted mean of its heaviest particle cluster.
struct PoseEstimate {
  core::Pose2 pose{};                                    ///< [m, m, rad] robot base in the map
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< of (x [m], y [m], yaw [rad])
  int particle_count = 0;                                ///< particles in the whole set
  int cluster_count = 0;                                 ///< hypotheses (connected bin groups)
  double cluster_weight = 0.0;                           ///< share of the weight in the best one
  bool valid = false;                                    ///< false until initialized
};

/// What update() did with its input.
enum class UpdateStatus {
  updated,            ///< motion + sensor update (+ resampling when due)
  odometry_jump,      ///< odometry stepped more than odom_jump_max_d / _a since the last call:
                      ///< the step was dropped as a reset, the scan was still applied
  skipped,            ///< moved less than update_min_d / update_min_a: nothing changed
  no_valid_beams,     ///< motion applied, but the scan had no usable beam (empty, all NaN)
  not_initialized,    ///< neither set_initial_pose() nor global_localization() yet
  rejected_odometry,  ///< non-finite odometry pose: ignored, state untouched
  rejected_scan,      ///< non-finite scan geometry (angles, range limits, mount): ignored
};

struct UpdateResult {
  UpdateStatus status = UpdateStatus::skipped;
  /// True when the scan was weighed into the filter (updated or odometry_jump).
  bool updated() const noexcept {
    return status == UpdateStatus::updated || status == UpdateStatus::odometry_jump;
  }
  explicit operator bool() const noexcept { return updated(); }
};

const char* to_string(UpdateStatus status) noexcept;

/// Adaptive Monte Carlo localization (KLD-sampling particle filter) on a static occupancy grid,
/// with nav2_amcl's models and parameter names.
///
/// Every buffer is sized at construction for max_particles and max_beams: update(),
/// set_initial_pose() and global_localization() never allocate, so the localization thread
/// may run it next to real-time threads. Not thread-safe: one thread owns an Amcl; publish
/// estimate() to others through a core::SeqLock.
class Amcl {
 public:
  /// Throws std::invalid_argument for an unusable config (min_particles > max_particles, ...)
  /// or a map without cells; start-up only (builds the likelihood field).
  Amcl(const config::AmclConfig& config, const OccupancyGrid& map,
       std::uint64_t seed = 0x5EEDA3C1ULL);

  /// Restarts the filter around `pose` (map frame) with a Gaussian of `covariance` over
  /// (x, y, yaw) using max_particles particles. Errors (state untouched): a non-finite pose,
  /// a covariance that is not finite, symmetric and positive semi-definite.
  core::Status set_initial_pose(const core::Pose2& pose, const Eigen::Matrix3d& covariance);

  /// Restarts the filter with max_particles poses uniform over the map's free cells and
  /// uniform headings. Error (state untouched) when the map has no free cell.
  core::Status global_localization();

  /// One filter step for a scan and the odometry pose (odom frame) at the scan's time.
  /// Gated by update_min_d / update_min_a; resamples every resample_interval sensor updates.
  /// Bad input (NaN odometry, broken scan geometry, NaN/inf/out-of-range beams, empty scans,
  /// odometry jumps) never corrupts the particles; the status says what happened.
  /// Real-time safe: no allocation.
  UpdateResult update(const core::Pose2& odom_pose, const LaserScan& scan);
  /// The same, fleet-aware: `others` are the other robots' discs (map frame) at the scan's
  /// time. Beams whose ray passes through one (grown by fleet_exclusion_margin) are dropped
  /// before weighting (health().beams_excluded_fleet counts them). Real-time safe.
  UpdateResult update(const core::Pose2& odom_pose, const LaserScan& scan,
                      std::span<const RobotDisc> others);

  const PoseEstimate& estimate() const noexcept { return estimate_; }
  /// The health signal after the last update (or restart).
  const LocalizationHealth& health() const noexcept { return health_; }
  std::span<const Particle> particles() const noexcept { return {particles_.data(), count_}; }
  bool initialized() const noexcept { return initialized_; }
  const config::AmclConfig& config() const noexcept { return config_; }
  /// Slow and fast averages of the scan likelihood (recovery_alpha_slow / _fast).
  double w_slow() const noexcept { return w_slow_; }
  double w_fast() const noexcept { return w_fast_; }

 private:
  void restart(std::size_t count);
  SensorWeights weigh(const LaserScan& scan, double range_max_m);
  void normalize(double total) noexcept;
  void resample() noexcept;
  core::Pose2 random_free_pose() noexcept;
  void compute_estimate() noexcept;
  void apply_motion(const core::Pose2& from, const core::Pose2& to) noexcept;
  /// After compute_estimate(): covariance, explained beams (when `scan_weighed`), the flag.
  void update_health(bool scan_weighed, std::size_t excluded, std::size_t skipped) noexcept;

  config::AmclConfig config_;
  std::size_t min_particles_ = 0;
  std::size_t max_particles_ = 0;
  core::GridGeometry geometry_;
  std::vector<std::uint32_t> free_cells_;  ///< indices of is_free() cells
  DiffDriveMotionModel motion_;
  LikelihoodFieldModel likelihood_;
  std::optional<BeamModel> beam_model_;
  BeamSelection selection_;
  PoseHistogram histogram_;
  Rng rng_;

  std::vector<Particle> particles_;   ///< capacity max_particles; first count_ are live
  std::vector<Particle> scratch_;     ///< resampling target, swapped with particles_
  std::vector<double> cumulative_;    ///< cumulative weights for the KLD sizing pass
  std::vector<std::uint32_t> slots_;  ///< histogram slot of each particle
  struct ClusterSums {
    double weight, x, y, cos_yaw, sin_yaw;
  };
  std::vector<ClusterSums> clusters_;
  std::size_t count_ = 0;

  bool initialized_ = false;
  bool have_odom_ = false;
  bool force_update_ = false;
  core::Pose2 odom_anchor_{};     ///< odometry at the last filter update
  core::Pose2 odom_last_seen_{};  ///< odometry at the last update() call
  int resample_count_ = 0;
  double w_slow_ = 0.0;
  double w_fast_ = 0.0;
  PoseEstimate estimate_{};
  core::Pose2 predicted_{};  ///< estimate_ moved by the odometry since (fleet exclusion)
  LocalizationHealth health_{};
  int good_streak_ = 0;  ///< updates in a row that met every health threshold
};

}  // namespace amr::localization
