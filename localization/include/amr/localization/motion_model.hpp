#pragma once

#include <span>

#include "amr/core/pose.hpp"
#include "amr/localization/particle.hpp"
#include "amr/localization/random.hpp"

namespace amr::localization {

/// Odometry noise of a differential drive, nav2_amcl's DifferentialMotionModel (Thrun et al.,
/// Probabilistic Robotics, table 5.6): the odometry step is split into rotate - translate -
/// rotate and each part gets Gaussian noise whose variance grows with the motion.
struct DiffDriveNoise {
  double alpha1 = 0.2;  ///< rotation noise from rotation
  double alpha2 = 0.2;  ///< rotation noise from translation
  double alpha3 = 0.2;  ///< translation noise from translation
  double alpha4 = 0.2;  ///< translation noise from rotation
};

/// The step between two odometry poses, decomposed once and then applied to every particle.
class DiffDriveMotionModel {
 public:
  explicit DiffDriveMotionModel(DiffDriveNoise noise) noexcept : noise_(noise) {}

  /// Moves every particle by the odometry step `odom_before` -> `odom_after` (odom frame),
  /// sampling fresh noise per particle. Real-time safe: no allocation.
  void apply(const core::Pose2& odom_before, const core::Pose2& odom_after,
             std::span<Particle> particles, Rng& rng) const noexcept;

  const DiffDriveNoise& noise() const noexcept { return noise_; }

 private:
  DiffDriveNoise noise_;
};

}  // namespace amr::localization
