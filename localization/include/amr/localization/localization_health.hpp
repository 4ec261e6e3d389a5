#pragma once

#include <cstddef>
#include <cstdint>

namespace amr::localization {

/// How far to trust the estimate, after each filter update. Trivially copyable, so the robot
/// node publishes it through a core::SeqLock; navigation slows down and stays out of regions
/// while `uncertain` (thresholds: the health_* keys of the amcl config).
struct LocalizationHealth {
  double cov_xx = 0.0;                   ///< [m^2] of the best cluster
  double cov_yy = 0.0;                   ///< [m^2]
  double cov_yaw = 0.0;                  ///< [rad^2]
  double explained_fraction = 0.0;       ///< [0..1] weighed beams ending within
                                         ///< health_explained_distance of the map at the estimate
  double cluster_weight = 0.0;           ///< [0..1] share of the weight in the best hypothesis
  std::size_t beams_weighed = 0;         ///< beams with a return after the fleet exclusion
  std::size_t beams_excluded_fleet = 0;  ///< beams through another robot's disc, dropped
  std::size_t beams_skipped = 0;         ///< left out by beam skipping (unmapped obstacles)
  std::uint64_t sensor_updates = 0;      ///< scans weighed since the last (re)start
  /// True when a threshold is violated (or before the filter started); clears only after
  /// health_clear_updates good updates in a row, so it does not flicker.
  bool uncertain = true;
};

}  // namespace amr::localization
