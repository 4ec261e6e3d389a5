#pragma once

#include <random>
#include <span>

#include "amr/core/grid.hpp"
#include "amr/core/pose.hpp"
#include "amr/localization/laser_scan.hpp"

namespace amr::sim {

/// A disc the lidar can hit (another robot).
struct Disc {
  core::Vec2 centre;
  double radius_m = 0.3;
};

struct LidarConfig {
  int beams = 360;  ///< over 360 degrees
  double range_max_m = 12.0;
  double noise_sigma_m = 0.01;  ///< Gaussian range noise
};

/// A 2D lidar at the robot's centre: rays cast against the world grid and the other robots'
/// discs, with Gaussian range noise from a seeded generator (runs repeat bit for bit).
class SimLidar {
 public:
  SimLidar(LidarConfig config, std::uint64_t seed);

  /// Fills `scan` (its buffer is reused) for a robot at `pose`.
  void scan(const core::Grid<std::uint8_t>& world, const core::Pose2& pose,
            std::span<const Disc> others, localization::LaserScan& scan);

  const LidarConfig& config() const noexcept { return config_; }

 private:
  LidarConfig config_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> noise_;
  std::vector<double> bearings_;
};

/// Distance along a ray from `origin` in direction `angle` to a disc, +inf when missed.
double ray_disc(core::Vec2 origin, double angle, const Disc& disc) noexcept;

}  // namespace amr::sim
