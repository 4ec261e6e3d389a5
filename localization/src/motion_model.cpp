#include "amr/localization/motion_model.hpp"

#include <algorithm>
#include <cmath>

#include "amr/core/angles.hpp"
#include "detail/fast_angle.hpp"

namespace amr::localization {
namespace {

/// The smaller of |a| and |a - pi|: driving backwards is not "turning around" (nav2_amcl).
double rotation_noise_magnitude(double a) noexcept {
  return std::min(std::abs(core::normalize_angle(a)),
                  std::abs(core::normalize_angle(a - core::kPi)));
}

}  // namespace

void DiffDriveMotionModel::apply(const core::Pose2& odom_before, const core::Pose2& odom_after,
                                 std::span<Particle> particles, Rng& rng) const noexcept {
  const double dx = odom_after.x - odom_before.x;
  const double dy = odom_after.y - odom_before.y;
  const double dyaw = core::shortest_angular_distance(odom_before.yaw, odom_after.yaw);
  const double trans = std::hypot(dx, dy);
  // Below 1 cm the heading of the step is noise; treat it as a turn on the spot.
  const double rot1 =
      trans < 0.01 ? 0.0 : core::shortest_angular_distance(odom_before.yaw, std::atan2(dy, dx));
  const double rot2 = core::shortest_angular_distance(rot1, dyaw);
  const double rot1_mag = rotation_noise_magnitude(rot1);
  const double rot2_mag = rotation_noise_magnitude(rot2);
  const DiffDriveNoise& a = noise_;
  const double trans_sq = trans * trans;
  const double sigma_rot1 = std::sqrt(a.alpha1 * rot1_mag * rot1_mag + a.alpha2 * trans_sq);
  const double sigma_trans = std::sqrt(a.alpha3 * trans_sq + a.alpha4 * rot1_mag * rot1_mag +
                                       a.alpha4 * rot2_mag * rot2_mag);
  const double sigma_rot2 = std::sqrt(a.alpha1 * rot2_mag * rot2_mag + a.alpha2 * trans_sq);

  for (Particle& p : particles) {
    const double rot1_hat = rot1 - rng.gaussian(sigma_rot1);
    const double trans_hat = trans - rng.gaussian(sigma_trans);
    const double rot2_hat = rot2 - rng.gaussian(sigma_rot2);
    const double heading = p.pose.yaw + rot1_hat;
    p.pose.x += trans_hat * std::cos(heading);
    p.pose.y += trans_hat * std::sin(heading);
    p.pose.yaw = detail::wrap_angle(heading + rot2_hat);
  }
}

}  // namespace amr::localization
