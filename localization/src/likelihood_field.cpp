#include "amr/localization/likelihood_field.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace amr::localization {
namespace {

/// 1D squared-distance transform of sampled function f (Felzenszwalb & Huttenlocher 2012).
/// v, z: scratch of n and n + 1 entries.
void distance_transform_1d(const double* f, int n, double* d, int* v, double* z) {
  int k = 0;
  v[0] = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  for (int q = 1; q < n; ++q) {
    const double fq = f[q] + static_cast<double>(q) * q;
    double s = (fq - (f[v[k]] + static_cast<double>(v[k]) * v[k])) / (2.0 * (q - v[k]));
    while (s <= z[k]) {
      --k;
      s = (fq - (f[v[k]] + static_cast<double>(v[k]) * v[k])) / (2.0 * (q - v[k]));
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) {
      ++k;
    }
    const double dq = q - v[k];
    d[q] = dq * dq + f[v[k]];
  }
}

}  // namespace

namespace detail {

std::vector<float> distance_transform(const std::vector<std::uint8_t>& seeds, int w, int h,
                                      double scale, double max_distance) {
  std::vector<float> out(seeds.size(), static_cast<float>(max_distance));
  if (w <= 0 || h <= 0) {
    return out;
  }
  // "Far" must exceed any real squared distance but stay finite (inf - inf would be NaN).
  const double far = 4.0 * (static_cast<double>(w) * w + static_cast<double>(h) * h) + 1.0;
  std::vector<double> sq(seeds.size());
  for (std::size_t i = 0; i < sq.size(); ++i) {
    sq[i] = seeds[i] != 0 ? 0.0 : far;
  }
  const int n_max = std::max(w, h);
  std::vector<double> f(static_cast<std::size_t>(n_max));
  std::vector<double> d(static_cast<std::size_t>(n_max));
  std::vector<int> v(static_cast<std::size_t>(n_max));
  std::vector<double> z(static_cast<std::size_t>(n_max) + 1);
  const auto wu = static_cast<std::size_t>(w);
  for (std::size_t x = 0; x < wu; ++x) {  // columns
    for (std::size_t y = 0; y < static_cast<std::size_t>(h); ++y) {
      f[y] = sq[y * wu + x];
    }
    distance_transform_1d(f.data(), h, d.data(), v.data(), z.data());
    for (std::size_t y = 0; y < static_cast<std::size_t>(h); ++y) {
      sq[y * wu + x] = d[y];
    }
  }
  for (std::size_t y = 0; y < static_cast<std::size_t>(h); ++y) {  // rows
    double* row = sq.data() + y * wu;
    std::copy(row, row + w, f.data());
    distance_transform_1d(f.data(), w, row, v.data(), z.data());
  }
  for (std::size_t i = 0; i < sq.size(); ++i) {
    // A cell still at `far` saw no seed at all (a map without obstacles).
    out[i] = sq[i] >= far ? static_cast<float>(max_distance)
                          : static_cast<float>(std::min(std::sqrt(sq[i]) * scale, max_distance));
  }
  return out;
}

}  // namespace detail

core::Grid<float> obstacle_distance_field(const OccupancyGrid& map, double max_distance_m) {
  const core::GridGeometry& g = map.geometry();
  std::vector<std::uint8_t> seeds(map.size());
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    seeds[i] = is_occupied(map[i]) ? 1 : 0;
  }
  core::Grid<float> out(g);
  out.cells() =
      detail::distance_transform(seeds, g.width, g.height, g.resolution_m, max_distance_m);
  return out;
}

LikelihoodFieldModel::LikelihoodFieldModel(const OccupancyGrid& map, LikelihoodFieldParams params)
    : params_(params), geometry_(map.geometry()) {
  // A lidar beam stops at an obstacle cell's face (cast_ray does so too), not at its centre.
  // Scoring end points against cell centres (nav2) pulls them up to half a cell into the
  // walls, a bias that only cancels in symmetric rooms. So the field lives on cell corners:
  // a corner touching an occupied cell is on an obstacle surface, and the distance between
  // two lattice points is exactly the distance to the nearest occupied square. A beam end
  // point reads the bilinear blend of its cell's four corners.
  //
  // Inside a wall or unknown space the distance is the depth below the surface that borders
  // free space: no beam can end there (it would have stopped at the face). nav2 scores such
  // end points at distance 0, the best score, so a particle that looks through a wall or
  // stands in one is rewarded; after a recovery rotation that pulled an estimate 1.9 m into
  // solid wall.
  const int w = geometry_.width;
  const int h = geometry_.height;
  const int vw = w + 1;
  const int vh = h + 1;
  const std::size_t corners = static_cast<std::size_t>(vw) * static_cast<std::size_t>(vh);
  std::vector<std::uint8_t> obstacle_seeds(corners, 0);
  std::vector<std::uint8_t> free_seeds(corners, 0);
  free_cells_.assign(map.size(), 0);
  for (int cy = 0; cy < h; ++cy) {
    for (int cx = 0; cx < w; ++cx) {
      const std::uint8_t v = map.at({cx, cy});
      const bool occupied = is_occupied(v);
      const bool free = is_free(v);
      free_cells_[static_cast<std::size_t>(cy) * static_cast<std::size_t>(w) +
                  static_cast<std::size_t>(cx)] = free ? 1 : 0;
      if (!occupied && !free) {
        continue;
      }
      for (int dy = 0; dy <= 1; ++dy) {
        for (int dx = 0; dx <= 1; ++dx) {
          const std::size_t k = static_cast<std::size_t>(cy + dy) * static_cast<std::size_t>(vw) +
                                static_cast<std::size_t>(cx + dx);
          (occupied ? obstacle_seeds : free_seeds)[k] = 1;
        }
      }
    }
  }
  const std::vector<float> to_obstacle = detail::distance_transform(
      obstacle_seeds, vw, vh, geometry_.resolution_m, params.likelihood_max_dist_m);
  const std::vector<float> to_free = detail::distance_transform(
      free_seeds, vw, vh, geometry_.resolution_m, params.likelihood_max_dist_m);
  const double denom = 2.0 * params.sigma_hit_m * params.sigma_hit_m;
  const auto term = [&](double d) {
    return static_cast<float>(params.z_hit * std::exp(-(d * d) / denom));
  };
  corner_distance_.resize(corners);
  corner_hit_term_.resize(corners);
  for (std::size_t i = 0; i < corners; ++i) {
    // A corner touching a free cell: the distance to the nearest wall face (0 on the face).
    // Any other corner lies inside a wall or unknown space: its depth below the free surface.
    corner_distance_[i] = to_free[i] > 0.0F ? to_free[i] : to_obstacle[i];
    corner_hit_term_[i] = term(corner_distance_[i]);
  }
  outside_hit_term_ = term(params.likelihood_max_dist_m);
  if (params.combination == LikelihoodCombination::product) {
    log_table_.resize(corner_hit_term_.size());
  }
}

float LikelihoodFieldModel::distance_at(core::Vec2 world) const noexcept {
  const core::Vec2 p = geometry_.world_to_grid(world);
  const auto w = static_cast<double>(geometry_.width);
  const auto h = static_cast<double>(geometry_.height);
  if (!(p.x >= 0.0 && p.y >= 0.0 && p.x < w && p.y < h)) {
    return static_cast<float>(params_.likelihood_max_dist_m);
  }
  return lookup(corner_distance_, static_cast<float>(p.x), static_cast<float>(p.y));
}

bool LikelihoodFieldModel::is_free_at(core::Vec2 world) const noexcept {
  const core::Vec2 p = geometry_.world_to_grid(world);
  if (!(p.x >= 0.0 && p.y >= 0.0 && p.x < geometry_.width && p.y < geometry_.height)) {
    return false;
  }
  return free_cells_[static_cast<std::size_t>(p.y) * static_cast<std::size_t>(geometry_.width) +
                     static_cast<std::size_t>(p.x)] != 0;
}

float LikelihoodFieldModel::hit_term_at(core::Vec2 world) const noexcept {
  const core::Vec2 p = geometry_.world_to_grid(world);
  const auto w = static_cast<double>(geometry_.width);
  const auto h = static_cast<double>(geometry_.height);
  if (!(p.x >= 0.0 && p.y >= 0.0 && p.x < w && p.y < h)) {
    return outside_hit_term_;
  }
  return lookup(corner_hit_term_, static_cast<float>(p.x), static_cast<float>(p.y));
}

void LikelihoodFieldModel::prepare_log_table(double rand_term) noexcept {
  if (log_table_rand_term_ == rand_term) {
    return;
  }
  for (std::size_t i = 0; i < corner_hit_term_.size(); ++i) {
    log_table_[i] = static_cast<float>(std::log(corner_hit_term_[i] + rand_term));
  }
  log_table_outside_ = std::log(outside_hit_term_ + rand_term);
  log_table_rand_term_ = rand_term;
}

void LikelihoodFieldModel::reserve_beam_skip(std::size_t max_particles, std::size_t max_beams) {
  skip_values_.assign(max_particles * max_beams, 0.0F);
  skip_near_.assign(max_beams, 0);
  skip_used_.assign(max_beams, 0);
  skip_stride_ = max_beams;
}

std::size_t LikelihoodFieldModel::count_free(std::span<const Particle> particles) const noexcept {
  std::size_t n = 0;
  for (const Particle& p : particles) {
    n += is_free_at(p.pose.position()) ? 1U : 0U;
  }
  return n;
}

template <bool IsProduct>
SensorWeights LikelihoodFieldModel::weigh_all(std::span<Particle> particles,
                                              std::span<const Beam> beams, double rand_term,
                                              std::span<double> scratch, bool free_only) noexcept {
  const core::GridGeometry& g = geometry_;
  const double inv_res = 1.0 / g.resolution_m;
  const auto w = static_cast<float>(g.width);
  const auto h = static_cast<float>(g.height);
  const double oc = std::cos(g.origin.yaw);
  const double os = std::sin(g.origin.yaw);
  const std::vector<float>& table = IsProduct ? log_table_ : corner_hit_term_;
  const auto outside =
      static_cast<float>(IsProduct ? log_table_outside_ : static_cast<double>(outside_hit_term_));
  const auto rand_f = static_cast<float>(rand_term);
  std::size_t hits = 0;
  for (const Beam& b : beams) {
    hits += b.max_range ? 0U : 1U;
  }
  // Beam skipping (nav2's do_beamskip, product model only): first every beam's log(pz) per
  // particle, counting the particles that see the beam end near a mapped obstacle; beams
  // that too few particles explain hit something unmapped and are left out of the product.
  const bool skip =
      IsProduct && params_.beam_skip.enabled && beam_skip_active_ && !skip_values_.empty() &&
      particles.size() * beams.size() <= skip_values_.size() && beams.size() <= skip_stride_;
  const auto near_log = static_cast<float>(std::log(
      params_.z_hit * std::exp(-(params_.beam_skip.distance_m * params_.beam_skip.distance_m) /
                               (2.0 * params_.sigma_hit_m * params_.sigma_hit_m)) +
      rand_term));
  if (skip) {
    std::fill_n(skip_near_.begin(), beams.size(), 0U);
  }
  double total = 0.0;
  double fit = 0.0;
  double max_log = -std::numeric_limits<double>::infinity();
  std::size_t weighed = 0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    Particle& particle = particles[i];
    // The particle in grid coordinates (cell units): each beam is then 4 mul + 4 add and a
    // bilinear read.
    const double rx = particle.pose.x - g.origin.x;
    const double ry = particle.pose.y - g.origin.y;
    const double gx = (oc * rx + os * ry) * inv_res;
    const double gy = (-os * rx + oc * ry) * inv_res;
    if (free_only &&
        !(gx >= 0.0 && gy >= 0.0 && gx < g.width && gy < g.height &&
          free_cells_[static_cast<std::size_t>(gy) * static_cast<std::size_t>(g.width) +
                      static_cast<std::size_t>(gx)] != 0)) {
      // A robot cannot stand in a wall or in unknown space: weighted out.
      if constexpr (IsProduct) {
        scratch[i] = -std::numeric_limits<double>::infinity();
      } else {
        particle.weight = 0.0;
      }
      continue;
    }
    ++weighed;
    const double yaw = particle.pose.yaw - g.origin.yaw;
    // Single precision per beam: grid positions stay exact to 1e-3 cell on 8000-cell maps,
    // and it trims the conversions around the float table.
    const auto c = static_cast<float>(std::cos(yaw) * inv_res);
    const auto s = static_cast<float>(std::sin(yaw) * inv_res);
    const auto fgx = static_cast<float>(gx);
    const auto fgy = static_cast<float>(gy);
    float p = IsProduct ? 0.0F : 1.0F;
    float* values = skip ? skip_values_.data() + i * beams.size() : nullptr;
    for (std::size_t j = 0; j < beams.size(); ++j) {
      const Beam& b = beams[j];
      if (b.max_range) {
        continue;
      }
      const float bx = b.end_x;
      const float by = b.end_y;
      const float ex = fgx + c * bx - s * by;
      const float ey = fgy + s * bx + c * by;
      const bool inside = ex >= 0.0F && ey >= 0.0F && ex < w && ey < h;
      const float v = inside ? lookup(table, ex, ey) : outside;
      if constexpr (IsProduct) {
        p += v;  // log(pz), blended
        if (skip) {
          values[j] = v;
          skip_near_[j] += v > near_log ? 1U : 0U;
        }
      } else {
        const float pz = v + rand_f;
        p += pz * pz * pz;
      }
    }
    if constexpr (IsProduct) {
      scratch[i] = p;  // log-likelihood; exponentiated below relative to the best
    } else {
      particle.weight *= p;
      total += particle.weight;
      fit = std::max(fit, static_cast<double>(p));
    }
  }
  std::size_t used = hits;
  if constexpr (IsProduct) {
    if (skip && weighed > 0) {
      const double need = params_.beam_skip.threshold * static_cast<double>(weighed);
      used = 0;
      for (std::size_t j = 0; j < beams.size(); ++j) {
        skip_used_[j] = !beams[j].max_range && static_cast<double>(skip_near_[j]) > need ? 1 : 0;
        used += skip_used_[j];
      }
      const std::size_t skipped = hits - used;
      // Most beams unexplained: the cloud is off, not the world (nav2's error condition);
      // weigh every beam so the filter can find its way back.
      if (static_cast<double>(skipped) >=
          params_.beam_skip.error_threshold * static_cast<double>(hits)) {
        used = hits;
      } else {
        for (std::size_t i = 0; i < particles.size(); ++i) {
          if (!(scratch[i] > -std::numeric_limits<double>::infinity())) {
            continue;
          }
          const float* values = skip_values_.data() + i * beams.size();
          float p = 0.0F;
          for (std::size_t j = 0; j < beams.size(); ++j) {
            p += skip_used_[j] != 0 ? values[j] : 0.0F;
          }
          scratch[i] = p;
        }
      }
    }
    for (std::size_t i = 0; i < particles.size(); ++i) {
      max_log = std::max(max_log, scratch[i]);
    }
    for (std::size_t i = 0; i < particles.size(); ++i) {
      particles[i].weight *= std::exp(scratch[i] - max_log);
      total += particles[i].weight;
    }
    fit = std::exp(max_log / static_cast<double>(std::max<std::size_t>(used, 1)));
  }
  SensorWeights out;
  out.total = total;
  out.best_fit = fit;
  out.beams_used = used;
  out.beams_skipped = hits - used;
  out.particles_weighed = weighed;
  return out;
}

SensorWeights LikelihoodFieldModel::weigh(std::span<Particle> particles,
                                          std::span<const Beam> beams, double range_max_m,
                                          std::span<double> scratch) noexcept {
  const double rand_term = range_max_m > 0.0 ? params_.z_rand / range_max_m : 0.0;
  // When no particle stands in free space at all (a map edit, a bad initial pose) the
  // free-space test would zero every weight: then weigh them all and let the scans decide.
  const bool free_only = params_.free_space_only && count_free(particles) > 0;
  if (params_.combination == LikelihoodCombination::product && scratch.size() >= particles.size()) {
    prepare_log_table(rand_term);  // once per range_max, so no log() per beam
    return weigh_all<true>(particles, beams, rand_term, scratch, free_only);
  }
  return weigh_all<false>(particles, beams, rand_term, scratch, free_only);
}

}  // namespace amr::localization
