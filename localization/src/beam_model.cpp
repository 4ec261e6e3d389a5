#include "amr/localization/beam_model.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

#include "amr/localization/ray_caster.hpp"

namespace amr::localization {

BeamModel::BeamModel(OccupancyGrid map, BeamModelParams params)
    : map_(std::move(map)), params_(params) {}

SensorWeights BeamModel::weigh(std::span<Particle> particles, std::span<const Beam> beams,
                               double range_max_m, const core::Pose2& mount) const noexcept {
  const BeamModelParams& m = params_;
  const double denom = 2.0 * m.sigma_hit_m * m.sigma_hit_m;
  const double rand_term = range_max_m > 0.0 ? m.z_rand / range_max_m : 0.0;
  // As in the likelihood field: a particle in a wall or in unknown space is weighted out,
  // unless no particle stands in free space at all.
  const auto stands_free = [&](const Particle& p) {
    const std::optional<core::Cell> c = map_.geometry().world_to_cell(p.pose.position());
    return c.has_value() && is_free(map_.at(*c));
  };
  std::size_t weighed = 0;
  for (const Particle& p : particles) {
    weighed += stands_free(p) ? 1U : 0U;
  }
  const bool free_only = weighed > 0;
  std::size_t hits = 0;
  for (const Beam& b : beams) {
    hits += b.max_range ? 0U : 1U;
  }
  double total = 0.0;
  double fit = 0.0;
  for (Particle& particle : particles) {
    if (free_only && !stands_free(particle)) {
      particle.weight = 0.0;
      continue;
    }
    const core::Pose2 sensor = core::compose(particle.pose, mount);
    double p = 1.0;
    for (const Beam& b : beams) {
      const double expected = std::min(
          cast_ray(map_, sensor.position(), sensor.yaw + b.bearing_rad, range_max_m), range_max_m);
      const double obs = b.range_m;
      const double z = obs - expected;
      double pz = m.z_hit * std::exp(-(z * z) / denom);
      if (z < 0.0) {
        pz += m.z_short * m.lambda_short * std::exp(-m.lambda_short * obs);
      }
      if (b.max_range) {
        pz += m.z_max;
      } else {
        pz += rand_term;
      }
      p += pz * pz * pz;
    }
    particle.weight *= p;
    total += particle.weight;
    fit = std::max(fit, p);
  }
  SensorWeights out;
  out.total = total;
  out.best_fit = fit;
  out.beams_used = hits;
  out.particles_weighed = free_only ? weighed : particles.size();
  return out;
}

}  // namespace amr::localization
