#include "amr/localization/amcl.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "amr/core/angles.hpp"

namespace amr::localization {
namespace {

std::size_t checked_particles(const config::AmclConfig& c) {
  if (c.min_particles <= 0 || c.max_particles < c.min_particles) {
    throw std::invalid_argument("amcl: expected 0 < min_particles <= max_particles, got " +
                                std::to_string(c.min_particles) + " and " +
                                std::to_string(c.max_particles));
  }
  return static_cast<std::size_t>(c.max_particles);
}

const OccupancyGrid& checked_map(const OccupancyGrid& map) {
  const core::Status s = map.geometry().validate();
  if (!s.ok()) {
    throw std::invalid_argument("amcl: unusable map: " + s.error().message);
  }
  if (map.size() != map.geometry().cell_count()) {
    throw std::invalid_argument("amcl: map has " + std::to_string(map.size()) +
                                " cells, its geometry says " +
                                std::to_string(map.geometry().cell_count()));
  }
  return map;
}

LikelihoodFieldParams likelihood_params(const config::AmclConfig& c) {
  LikelihoodFieldParams p;
  p.combination = c.laser_model_type == "likelihood_field_prob"
                      ? LikelihoodCombination::product
                      : LikelihoodCombination::nav2_cube_sum;
  p.z_hit = c.z_hit;
  p.z_rand = c.z_rand;
  p.sigma_hit_m = c.sigma_hit;
  p.likelihood_max_dist_m = c.laser_likelihood_max_dist;
  p.beam_skip = {c.do_beamskip, c.beam_skip_distance, c.beam_skip_threshold,
                 c.beam_skip_error_threshold};
  return p;
}

bool finite_scan_geometry(const LaserScan& scan) noexcept {
  return std::isfinite(scan.angle_min) && std::isfinite(scan.angle_increment) &&
         std::isfinite(scan.range_min) && std::isfinite(scan.range_max) && scan.range_max > 0.0 &&
         scan.range_min >= 0.0 && scan.range_min < scan.range_max &&
         core::is_finite(scan.sensor_pose);
}

}  // namespace

const char* to_string(UpdateStatus status) noexcept {
  switch (status) {
    case UpdateStatus::updated:
      return "updated";
    case UpdateStatus::odometry_jump:
      return "odometry_jump";
    case UpdateStatus::skipped:
      return "skipped";
    case UpdateStatus::no_valid_beams:
      return "no_valid_beams";
    case UpdateStatus::not_initialized:
      return "not_initialized";
    case UpdateStatus::rejected_odometry:
      return "rejected_odometry";
    case UpdateStatus::rejected_scan:
      return "rejected_scan";
  }
  return "unknown";
}

Amcl::Amcl(const config::AmclConfig& config, const OccupancyGrid& map, std::uint64_t seed)
    : config_(config),
      min_particles_(static_cast<std::size_t>(std::max(config.min_particles, 1))),
      max_particles_(checked_particles(config)),
      geometry_(checked_map(map).geometry()),
      motion_(DiffDriveNoise{config.alpha1, config.alpha2, config.alpha3, config.alpha4}),
      likelihood_(map, likelihood_params(config)),
      selection_(config.max_beams),
      histogram_(max_particles_),
      rng_(seed),
      particles_(max_particles_),
      scratch_(max_particles_),
      cumulative_(max_particles_),
      slots_(max_particles_),
      clusters_(max_particles_ + 1) {
  if (config.laser_model_type == "beam") {
    beam_model_.emplace(map, BeamModelParams{config.z_hit, config.z_short, config.z_max,
                                             config.z_rand, config.sigma_hit, config.lambda_short});
  } else if (config.laser_model_type != "likelihood_field" &&
             config.laser_model_type != "likelihood_field_prob") {
    throw std::invalid_argument(
        "amcl.laser_model_type: expected likelihood_field, likelihood_field_prob or beam, got '" +
        config.laser_model_type + "'");
  }
  if (config.do_beamskip && config.laser_model_type == "likelihood_field_prob") {
    likelihood_.reserve_beam_skip(max_particles_,
                                  static_cast<std::size_t>(std::max(config.max_beams, 2)));
  }
  for (std::size_t i = 0; i < map.size(); ++i) {
    if (is_free(map[i])) {
      free_cells_.push_back(static_cast<std::uint32_t>(i));
    }
  }
}

void Amcl::restart(std::size_t count) {
  count_ = count;
  const double w = 1.0 / static_cast<double>(count);
  for (std::size_t i = 0; i < count; ++i) {
    particles_[i].weight = w;
  }
  initialized_ = true;
  have_odom_ = false;  // the next update() anchors odometry and weighs its scan
  force_update_ = true;
  resample_count_ = 0;
  w_slow_ = 0.0;
  w_fast_ = 0.0;
  health_ = LocalizationHealth{};
  good_streak_ = 0;
  compute_estimate();
  update_health(false, 0, 0);
}

core::Status Amcl::set_initial_pose(const core::Pose2& pose, const Eigen::Matrix3d& covariance) {
  if (!core::is_finite(pose)) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            "amcl initial pose: expected finite x, y, yaw");
  }
  const double scale =
      covariance.allFinite() ? std::max(1.0, covariance.cwiseAbs().maxCoeff()) : 0.0;
  if (!covariance.allFinite() ||
      (covariance - covariance.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            "amcl initial pose: expected a finite, symmetric 3x3 covariance");
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(covariance);
  const double tolerance = 1e-9 * scale;
  if (eig.info() != Eigen::Success || eig.eigenvalues().minCoeff() < -tolerance) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            "amcl initial pose: expected a positive semi-definite covariance");
  }
  // x = mean + V sqrt(L) n with n ~ N(0, I): exact for singular covariances too.
  const Eigen::Matrix3d spread =
      eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  for (std::size_t i = 0; i < max_particles_; ++i) {
    const Eigen::Vector3d n(rng_.gaussian(1.0), rng_.gaussian(1.0), rng_.gaussian(1.0));
    const Eigen::Vector3d d = spread * n;
    particles_[i].pose = {pose.x + d.x(), pose.y + d.y(), core::normalize_angle(pose.yaw + d.z())};
  }
  restart(max_particles_);
  return {};
}

core::Status Amcl::global_localization() {
  if (free_cells_.empty()) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            "amcl global localization: the map has no free cell");
  }
  for (std::size_t i = 0; i < max_particles_; ++i) {
    particles_[i].pose = random_free_pose();
  }
  restart(max_particles_);
  return {};
}

core::Pose2 Amcl::random_free_pose() noexcept {
  const std::uint32_t index = free_cells_[rng_.below(free_cells_.size())];
  const core::Cell c = geometry_.cell_of_index(index);
  const core::Vec2 p = geometry_.grid_to_world(
      {static_cast<double>(c.x) + rng_.uniform(), static_cast<double>(c.y) + rng_.uniform()});
  return {p.x, p.y, rng_.uniform(-core::kPi, core::kPi)};
}

UpdateResult Amcl::update(const core::Pose2& odom_pose, const LaserScan& scan) {
  return update(odom_pose, scan, {});
}

void Amcl::apply_motion(const core::Pose2& from, const core::Pose2& to) noexcept {
  motion_.apply(from, to, {particles_.data(), count_}, rng_);
  predicted_ = core::compose(predicted_, core::relative(from, to));
}

UpdateResult Amcl::update(const core::Pose2& odom_pose, const LaserScan& scan,
                          std::span<const RobotDisc> others) {
  if (!initialized_) {
    return {UpdateStatus::not_initialized};
  }
  if (!core::is_finite(odom_pose)) {
    return {UpdateStatus::rejected_odometry};
  }
  if (!finite_scan_geometry(scan)) {
    return {UpdateStatus::rejected_scan};
  }
  bool jumped = false;
  if (!have_odom_) {
    odom_anchor_ = odom_pose;
    odom_last_seen_ = odom_pose;
    have_odom_ = true;
  } else {
    const double step_d = core::distance(odom_last_seen_.position(), odom_pose.position());
    const double step_a =
        std::abs(core::shortest_angular_distance(odom_last_seen_.yaw, odom_pose.yaw));
    if (step_d > config_.odom_jump_max_d || step_a > config_.odom_jump_max_a) {
      // A reset of the odom frame, not motion: keep what odometry said up to the jump, then
      // re-anchor at the new frame; the scan below re-weighs the unchanged hypotheses.
      apply_motion(odom_anchor_, odom_last_seen_);
      odom_anchor_ = odom_pose;
      force_update_ = true;
      jumped = true;
    }
    odom_last_seen_ = odom_pose;
  }

  const double moved_d = core::distance(odom_anchor_.position(), odom_pose.position());
  const double moved_a = std::abs(core::shortest_angular_distance(odom_anchor_.yaw, odom_pose.yaw));
  if (!force_update_ && moved_d < config_.update_min_d && moved_a < config_.update_min_a) {
    return {UpdateStatus::skipped};
  }
  if (moved_d > 0.0 || moved_a > 0.0) {
    apply_motion(odom_anchor_, odom_pose);
  }
  odom_anchor_ = odom_pose;

  const RangeWindow window = range_window(scan, config_.laser_min_range, config_.laser_max_range);
  std::size_t beams = selection_.select(scan, window, beam_model_.has_value());
  const std::size_t excluded = exclude_fleet_beams(selection_, predicted_, scan.sensor_pose, others,
                                                   config_.fleet_exclusion_margin);
  beams -= excluded;
  const bool any_hit = std::any_of(selection_.beams().begin(), selection_.beams().end(),
                                   [](const Beam& b) { return !b.max_range; });
  if (beams == 0 || !any_hit) {
    compute_estimate();  // the particles moved with odometry
    update_health(false, excluded, 0);
    return {UpdateStatus::no_valid_beams};
  }
  force_update_ = false;

  const SensorWeights weights = weigh(scan, window.max_m);
  normalize(weights.total);
  // The best particle's fit, independent of the particle count (nav2 averages the weights
  // over the count, which KLD changes, and injected particles drag its average down).
  const double fit = weights.best_fit;
  if (std::isfinite(fit) && fit > 0.0) {
    w_slow_ = w_slow_ == 0.0 ? fit : w_slow_ + config_.recovery_alpha_slow * (fit - w_slow_);
    w_fast_ = w_fast_ == 0.0 ? fit : w_fast_ + config_.recovery_alpha_fast * (fit - w_fast_);
  }
  if (++resample_count_ % config_.resample_interval == 0) {
    resample();
  }
  compute_estimate();
  ++health_.sensor_updates;
  update_health(true, excluded, weights.beams_skipped);
  return {jumped ? UpdateStatus::odometry_jump : UpdateStatus::updated};
}

void Amcl::update_health(bool scan_weighed, std::size_t excluded, std::size_t skipped) noexcept {
  LocalizationHealth& h = health_;
  h.cov_xx = estimate_.covariance(0, 0);
  h.cov_yy = estimate_.covariance(1, 1);
  h.cov_yaw = estimate_.covariance(2, 2);
  h.cluster_weight = estimate_.cluster_weight;
  h.beams_excluded_fleet = excluded;
  h.beams_skipped = skipped;
  if (scan_weighed) {
    const core::Pose2& e = estimate_.pose;
    const double c = std::cos(e.yaw);
    const double s = std::sin(e.yaw);
    std::size_t weighed = 0;
    std::size_t explained = 0;
    for (const Beam& b : selection_.beams()) {
      if (b.max_range) {
        continue;
      }
      ++weighed;
      const core::Vec2 end{e.x + c * b.end_x_m - s * b.end_y_m,
                           e.y + s * b.end_x_m + c * b.end_y_m};
      explained += likelihood_.distance_at(end) <= config_.health_explained_distance ? 1U : 0U;
    }
    h.beams_weighed = weighed;
    h.explained_fraction =
        weighed > 0 ? static_cast<double>(explained) / static_cast<double>(weighed) : 0.0;
  } else if (h.sensor_updates > 0) {
    h.beams_weighed = 0;  // a scan came but nothing in it could be weighed
    h.explained_fraction = 0.0;
  }
  const double std_xy = std::sqrt(std::max({h.cov_xx, h.cov_yy, 0.0}));
  const double std_yaw = std::sqrt(std::max(h.cov_yaw, 0.0));
  bool good = estimate_.valid && std_xy <= config_.health_max_std_xy &&
              std_yaw <= config_.health_max_std_yaw &&
              h.cluster_weight >= config_.health_min_cluster_weight;
  if (h.sensor_updates > 0) {
    good = good && h.explained_fraction >= config_.health_min_explained_fraction;
  }
  if (!good) {
    good_streak_ = 0;
    h.uncertain = true;
  } else if (h.sensor_updates == 0) {
    h.uncertain = false;  // a confident initial pose: trusted until a scan says otherwise
  } else if (++good_streak_ >= config_.health_clear_updates) {
    h.uncertain = false;
  }
}

SensorWeights Amcl::weigh(const LaserScan& scan, double range_max_m) {
  const std::span<Particle> live(particles_.data(), count_);
  if (beam_model_) {
    return beam_model_->weigh(live, selection_.beams(), range_max_m, scan.sensor_pose);
  }
  // Beam skipping needs a cloud that agrees on which beams the map explains; a spread one
  // (after global localization, a wrong initial pose) would skip the very beams that could
  // pull it together, so while the health says "uncertain" every beam counts.
  likelihood_.set_beam_skip_active(!health_.uncertain);
  return likelihood_.weigh(live, selection_.beams(), range_max_m, cumulative_);
}

void Amcl::normalize(double total) noexcept {
  if (!(std::isfinite(total) && total > 0.0)) {
    const double w = 1.0 / static_cast<double>(count_);
    for (std::size_t i = 0; i < count_; ++i) {
      particles_[i].weight = w;
    }
    return;
  }
  for (std::size_t i = 0; i < count_; ++i) {
    particles_[i].weight /= total;
  }
}

void Amcl::resample() noexcept {
  double w_diff = 0.0;
  if (config_.recovery_alpha_slow > 0.0 && config_.recovery_alpha_fast > 0.0 && w_slow_ > 0.0 &&
      !free_cells_.empty()) {
    w_diff = std::max(0.0, 1.0 - w_fast_ / w_slow_);
  }

  // Sizing pass (KLD): draw from the weighted set until the number of samples covers the
  // number of occupied bins (nav2's pf_update_resample loop). Only bins are kept.
  double running = 0.0;
  for (std::size_t i = 0; i < count_; ++i) {
    running += particles_[i].weight;
    cumulative_[i] = running;
  }
  const auto last = cumulative_.begin() + static_cast<std::ptrdiff_t>(count_);
  histogram_.clear();
  std::size_t bins_seen = 0;
  std::size_t limit = max_particles_;
  std::size_t target = 0;
  if (min_particles_ == max_particles_) {
    target = max_particles_;  // a fixed-size filter: nothing for KLD to decide
  }
  while (target < max_particles_) {
    core::Pose2 pose;
    if (w_diff > 0.0 && rng_.uniform() < w_diff) {
      pose = random_free_pose();
    } else {
      const double u = rng_.uniform() * running;
      const auto it = std::upper_bound(cumulative_.begin(), last, u);
      pose = particles_[std::min<std::size_t>(static_cast<std::size_t>(it - cumulative_.begin()),
                                              count_ - 1)]
                 .pose;
    }
    histogram_.insert(pose);
    ++target;
    if (histogram_.bin_count() != bins_seen) {
      bins_seen = histogram_.bin_count();
      limit = static_cast<std::size_t>(kld_sample_limit(
          bins_seen, config_.pf_err, config_.pf_z, config_.min_particles, config_.max_particles));
    }
    if (target > limit) {
      break;
    }
  }
  target = std::clamp(target, min_particles_, max_particles_);

  // Low-variance (systematic) resampling of `target` particles: one random offset, evenly
  // spaced pointers; lower variance than drawing independently and O(N).
  const double step = running / static_cast<double>(target);
  double pointer = rng_.uniform() * step;
  double cumulative = particles_[0].weight;
  std::size_t source = 0;
  const double weight = 1.0 / static_cast<double>(target);
  for (std::size_t m = 0; m < target; ++m) {
    const double u = pointer + static_cast<double>(m) * step;
    while (u > cumulative && source + 1 < count_) {
      ++source;
      cumulative += particles_[source].weight;
    }
    if (w_diff > 0.0 && rng_.uniform() < w_diff) {
      scratch_[m].pose = random_free_pose();
    } else {
      scratch_[m].pose = particles_[source].pose;
    }
    scratch_[m].weight = weight;
  }
  std::swap(particles_, scratch_);
  count_ = target;
  // nav2 zeroes w_slow and w_fast here after an injection; both then restart from the same
  // (bad) fit and injection stops after one round, so a kidnapped robot stays lost. We keep
  // the averages (Probabilistic Robotics, Augmented_MCL): injection goes on while the recent
  // fit is worse than the long-run one, and stops once the filter has found the robot again.
}

void Amcl::compute_estimate() noexcept {
  histogram_.clear();
  for (std::size_t i = 0; i < count_; ++i) {
    slots_[i] = histogram_.insert(particles_[i].pose);
  }
  const std::size_t clusters = histogram_.label_clusters();
  std::fill_n(clusters_.begin(), clusters + 1, ClusterSums{0.0, 0.0, 0.0, 0.0, 0.0});
  double total = 0.0;
  for (std::size_t i = 0; i < count_; ++i) {
    const std::uint32_t slot = slots_[i];
    const std::size_t k = slot == PoseHistogram::kNone ? clusters : histogram_.cluster_of(slot);
    const Particle& p = particles_[i];
    ClusterSums& s = clusters_[k];
    s.weight += p.weight;
    s.x += p.weight * p.pose.x;
    s.y += p.weight * p.pose.y;
    s.cos_yaw += p.weight * std::cos(p.pose.yaw);
    s.sin_yaw += p.weight * std::sin(p.pose.yaw);
    total += p.weight;
  }
  std::size_t best = 0;
  for (std::size_t k = 1; k < clusters; ++k) {
    if (clusters_[k].weight > clusters_[best].weight) {
      best = k;
    }
  }
  const ClusterSums& b = clusters_[best];
  if (!(b.weight > 0.0)) {
    estimate_.valid = false;
    return;
  }
  const core::Pose2 mean{b.x / b.weight, b.y / b.weight, std::atan2(b.sin_yaw, b.cos_yaw)};
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < count_; ++i) {
    const std::uint32_t slot = slots_[i];
    if (slot == PoseHistogram::kNone || histogram_.cluster_of(slot) != best) {
      continue;
    }
    const Particle& p = particles_[i];
    const Eigen::Vector3d d(p.pose.x - mean.x, p.pose.y - mean.y,
                            core::shortest_angular_distance(mean.yaw, p.pose.yaw));
    cov += p.weight * (d * d.transpose());
  }
  estimate_.pose = mean;
  predicted_ = mean;
  estimate_.covariance = cov / b.weight;
  estimate_.particle_count = static_cast<int>(count_);
  estimate_.cluster_count = static_cast<int>(clusters);
  estimate_.cluster_weight = total > 0.0 ? b.weight / total : 0.0;
  estimate_.valid = true;
}

}  // namespace amr::localization
