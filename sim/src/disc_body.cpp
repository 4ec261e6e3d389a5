#include "amr/sim/disc_body.hpp"

#include <cmath>

#include "amr/core/angles.hpp"

namespace amr::sim {

void DiscBody::advance(double left_m_s, double right_m_s, double track_width_m,
                       double dt_s) noexcept {
  const double v = 0.5 * (left_m_s + right_m_s);
  const double w = (right_m_s - left_m_s) / track_width_m;
  velocity = {v, w};
  const double dtheta = w * dt_s;
  double dx = v * dt_s;
  double dy = 0.0;
  if (std::abs(dtheta) > 1e-12) {
    const double radius = v / w;
    dx = radius * std::sin(dtheta);
    dy = radius * (1.0 - std::cos(dtheta));
  }
  const double c = std::cos(pose.yaw);
  const double s = std::sin(pose.yaw);
  pose = {pose.x + c * dx - s * dy, pose.y + s * dx + c * dy,
          core::normalize_angle(pose.yaw + dtheta)};
}

}  // namespace amr::sim
