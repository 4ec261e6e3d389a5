#include "amr/sim/lidar.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "amr/localization/ray_caster.hpp"

namespace amr::sim {

SimLidar::SimLidar(LidarConfig config, std::uint64_t seed)
    : config_(config), rng_(seed), noise_(0.0, config.noise_sigma_m) {
  const double step = 2.0 * std::numbers::pi / config_.beams;
  for (int i = 0; i < config_.beams; ++i) {
    bearings_.push_back(-std::numbers::pi + step * i);
  }
}

double ray_disc(core::Vec2 origin, double angle, const Disc& disc) noexcept {
  const double dx = std::cos(angle);
  const double dy = std::sin(angle);
  const double ox = origin.x - disc.centre.x;
  const double oy = origin.y - disc.centre.y;
  const double b = ox * dx + oy * dy;
  const double c = ox * ox + oy * oy - disc.radius_m * disc.radius_m;
  const double disc_term = b * b - c;
  if (disc_term < 0.0) {
    return std::numeric_limits<double>::infinity();
  }
  const double t = -b - std::sqrt(disc_term);
  return t >= 0.0 ? t : std::numeric_limits<double>::infinity();
}

void SimLidar::scan(const core::Grid<std::uint8_t>& world, const core::Pose2& pose,
                    std::span<const Disc> others, localization::LaserScan& out) {
  out.angle_min = bearings_.front();
  out.angle_increment = 2.0 * std::numbers::pi / config_.beams;
  out.range_min = 0.05;
  out.range_max = config_.range_max_m;
  out.sensor_pose = {};
  out.ranges.resize(bearings_.size());
  localization::cast_scan(world, pose, bearings_, config_.range_max_m, out.ranges, {false, true});
  for (std::size_t i = 0; i < bearings_.size(); ++i) {
    double r = out.ranges[i];
    const double angle = pose.yaw + bearings_[i];
    for (const Disc& d : others) {
      r = std::min(r, ray_disc(pose.position(), angle, d));
    }
    if (std::isfinite(r)) {
      r = std::max(out.range_min, r + noise_(rng_));
      if (r >= config_.range_max_m) {
        r = std::numeric_limits<double>::infinity();
      }
    }
    out.ranges[i] = r;
  }
}

}  // namespace amr::sim
