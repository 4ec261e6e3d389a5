#pragma once

#include <span>

#include "amr/localization/beam_selection.hpp"
#include "amr/localization/likelihood_field.hpp"
#include "amr/localization/map_convention.hpp"
#include "amr/localization/particle.hpp"

namespace amr::localization {

struct BeamModelParams {
  double z_hit = 0.5;
  double z_short = 0.05;
  double z_max = 0.05;
  double z_rand = 0.5;
  double sigma_hit_m = 0.2;   ///< [m]
  double lambda_short = 0.1;  ///< [1/m]
};

/// nav2_amcl's BeamModel: each beam's range is compared with the range ray-cast in the map
/// from the particle's sensor pose (Gaussian hit, exponential short, max and random parts),
/// weight *= 1 + sum(pz^3). One ray cast per particle and beam: an order of magnitude slower
/// than the likelihood field; offered for Nav2 parity (laser_model_type: beam).
class BeamModel {
 public:
  /// Copies the map (start-up only).
  BeamModel(OccupancyGrid map, BeamModelParams params);

  /// Multiplies every particle's weight by its scan likelihood and returns the new total.
  /// `mount` is the sensor's pose on the robot. Real-time safe: no allocation.
  SensorWeights weigh(std::span<Particle> particles, std::span<const Beam> beams,
                      double range_max_m, const core::Pose2& mount) const noexcept;

 private:
  OccupancyGrid map_;
  BeamModelParams params_;
};

}  // namespace amr::localization
