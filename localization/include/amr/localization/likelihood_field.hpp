#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "amr/localization/beam_selection.hpp"
#include "amr/localization/map_convention.hpp"
#include "amr/localization/particle.hpp"

namespace amr::localization {

/// Euclidean distance [m] from every cell centre to the nearest occupied cell centre
/// (is_occupied()), clamped at `max_distance_m`; exact (Felzenszwalb-Huttenlocher transform,
/// linear in the cell count). A map without obstacles gives max_distance_m everywhere.
core::Grid<float> obstacle_distance_field(const OccupancyGrid& map, double max_distance_m);

namespace detail {
/// Euclidean distance transform of a w x h row-major mask (non-zero = seed), times `scale`,
/// clamped at `max_distance`.
std::vector<float> distance_transform(const std::vector<std::uint8_t>& seeds, int w, int h,
                                      double scale, double max_distance);
}  // namespace detail

/// How the beams' scores pz combine into a particle's likelihood.
enum class LikelihoodCombination {
  nav2_cube_sum,  ///< 1 + sum(pz^3): nav2_amcl "likelihood_field"; flat, forgiving
  product,        ///< prod(pz) (Thrun's likelihood field): nav2 "likelihood_field_prob"
                  ///< without beam skipping; sharp, converges fast
};

/// What a sensor model did to the weights.
struct SensorWeights {
  double total = 0.0;  ///< sum of the new (unnormalized) weights
  /// How well the best particle explains the scan (its likelihood; per-beam geometric mean
  /// for the product), which w_slow / w_fast average. The best rather than the mean (nav2):
  /// injected random particles do not drag it down, so injection cannot feed on itself.
  double best_fit = 0.0;
  std::size_t beams_used = 0;         ///< beams with a return that went into the weights
  std::size_t beams_skipped = 0;      ///< left out by beam skipping (unmapped obstacles)
  std::size_t particles_weighed = 0;  ///< in free space (the rest were weighted out)
};

/// nav2_amcl's beam skipping for the product model (its names): a beam is used only when
/// more than `threshold` of the particles see its end point within `distance_m` of a mapped
/// obstacle; when `error_threshold` or more of the beams would be skipped, all are used (the
/// cloud is off, not the world).
struct BeamSkipParams {
  bool enabled = false;          ///< do_beamskip
  double distance_m = 0.5;       ///< [m] beam_skip_distance
  double threshold = 0.3;        ///< [0..1] beam_skip_threshold
  double error_threshold = 0.9;  ///< [0..1] beam_skip_error_threshold
};

struct LikelihoodFieldParams {
  LikelihoodCombination combination = LikelihoodCombination::nav2_cube_sum;
  double z_hit = 0.5;
  double z_rand = 0.5;
  double sigma_hit_m = 0.2;            ///< [m]
  double likelihood_max_dist_m = 2.0;  ///< [m] distance field clamp (and value off the map)
  BeamSkipParams beam_skip{};
  /// Particles whose centre lies in an occupied or unknown cell (or off the map) get weight
  /// 0: a robot cannot stand there. Not in nav2.
  bool free_space_only = true;
};

/// nav2_amcl's LikelihoodFieldModel: a beam end point at distance d from the nearest obstacle
/// scores pz = z_hit exp(-d^2 / 2 sigma^2) + z_rand / range_max, and a particle's weight is
/// multiplied by 1 + sum(pz^3) (or by prod(pz), see LikelihoodCombination). The Gaussian term is
/// precomputed at cell corners (distance to the obstacle faces, see the constructor) and blended
/// bilinearly, so an update costs four table reads per particle and beam and scores a beam ending
/// on a wall face exactly.
class LikelihoodFieldModel {
 public:
  /// Builds the distance field (allocates; start-up only).
  LikelihoodFieldModel(const OccupancyGrid& map, LikelihoodFieldParams params);

  /// Sizes the beam-skipping buffers (particles x beams values; start-up only, allocates).
  /// Without it, or for more particles or beams than reserved, beams are never skipped.
  void reserve_beam_skip(std::size_t max_particles, std::size_t max_beams);
  /// Turns beam skipping off (and on again, when enabled in the params) between updates.
  void set_beam_skip_active(bool active) noexcept { beam_skip_active_ = active; }

  /// Multiplies every particle's weight by its scan likelihood. Max-range beams are ignored.
  /// The product combination keeps log-likelihoods in `scratch` (>= particles.size(); it
  /// falls back to the cube sum without) and scales them by the best particle's, so 60 beams
  /// of small pz cannot underflow. Particles outside free space get weight 0 (unless none is
  /// inside: then all are weighed). Real-time safe: no allocation.
  SensorWeights weigh(std::span<Particle> particles, std::span<const Beam> beams,
                      double range_max_m, std::span<double> scratch = {}) noexcept;

  /// The hit term z_hit exp(-d^2 / 2 sigma^2) a beam ending at `world` [m] scores.
  float hit_term_at(core::Vec2 world) const noexcept;
  /// [m] the distance d the model uses at `world`: to the nearest obstacle face in free space,
  /// the depth below the free surface inside walls and unknown space; clamped at
  /// likelihood_max_dist (also off the map).
  float distance_at(core::Vec2 world) const noexcept;
  /// True when `world` lies in a free cell of the map (is_free()).
  bool is_free_at(core::Vec2 world) const noexcept;
  const LikelihoodFieldParams& params() const noexcept { return params_; }

 private:
  /// Bilinear blend of a corner table at grid position (x, y) [cells], inside the grid.
  float lookup(const std::vector<float>& table, float x, float y) const noexcept {
    const auto ix = static_cast<std::size_t>(x);
    const auto iy = static_cast<std::size_t>(y);
    const float fx = x - static_cast<float>(ix);
    const float fy = y - static_cast<float>(iy);
    const std::size_t stride = static_cast<std::size_t>(geometry_.width) + 1;
    const float* row0 = table.data() + iy * stride + ix;
    const float* row1 = row0 + stride;
    const float bottom = row0[0] + fx * (row0[1] - row0[0]);
    const float top = row1[0] + fx * (row1[1] - row1[0]);
    return bottom + fy * (top - bottom);
  }

  LikelihoodFieldParams params_;
  core::GridGeometry geometry_;
  std::vector<float> corner_distance_;    ///< [m] (width + 1) x (height + 1) corners, row-major
  std::vector<float> corner_hit_term_;    ///< the hit term of corner_distance_
  std::vector<std::uint8_t> free_cells_;  ///< per cell: 1 = is_free()
  float outside_hit_term_ = 0.0F;
  /// Product combination: log(hit term + z_rand / range_max) per corner, rebuilt (in place)
  /// only when range_max changes.
  void prepare_log_table(double rand_term) noexcept;
  std::size_t count_free(std::span<const Particle> particles) const noexcept;
  template <bool IsProduct>
  SensorWeights weigh_all(std::span<Particle> particles, std::span<const Beam> beams,
                          double rand_term, std::span<double> scratch, bool free_only) noexcept;
  std::vector<float> skip_values_;        ///< beam skipping: log(pz) per particle and beam
  std::vector<std::uint32_t> skip_near_;  ///< per beam: particles that explain it
  std::vector<std::uint8_t> skip_used_;   ///< per beam: 1 = weighed
  std::size_t skip_stride_ = 0;
  bool beam_skip_active_ = true;
  std::vector<float> log_table_;
  double log_table_outside_ = 0.0;
  double log_table_rand_term_ = -1.0;
};

}  // namespace amr::localization
