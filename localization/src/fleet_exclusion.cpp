#include "amr/localization/fleet_exclusion.hpp"

#include <algorithm>
#include <cmath>

namespace amr::localization {

bool segment_within(core::Vec2 a, core::Vec2 b, core::Vec2 center, double radius_m) noexcept {
  const core::Vec2 ab = b - a;
  const double len_sq = core::dot(ab, ab);
  const double t = len_sq > 0.0 ? std::clamp(core::dot(center - a, ab) / len_sq, 0.0, 1.0) : 0.0;
  const core::Vec2 closest = a + t * ab;
  const core::Vec2 d = center - closest;
  return core::dot(d, d) <= radius_m * radius_m;
}

std::size_t exclude_fleet_beams(BeamSelection& beams, const core::Pose2& robot_pose,
                                const core::Pose2& sensor_mount, std::span<const RobotDisc> others,
                                double margin_m) noexcept {
  if (others.empty()) {
    return 0;
  }
  const core::Vec2 sensor = core::compose(robot_pose, sensor_mount).position();
  const double c = std::cos(robot_pose.yaw);
  const double s = std::sin(robot_pose.yaw);
  return beams.erase_if([&](const Beam& b) {
    const core::Vec2 end{robot_pose.x + c * b.end_x_m - s * b.end_y_m,
                         robot_pose.y + s * b.end_x_m + c * b.end_y_m};
    return std::any_of(others.begin(), others.end(), [&](const RobotDisc& o) {
      const double r = o.radius_m + margin_m;
      const core::Vec2 d = o.center - robot_pose.position();
      if (!(r > 0.0) || core::dot(d, d) <= o.radius_m * o.radius_m) {
        return false;  // no disc, or one that holds us: not another robot we can see
      }
      return segment_within(sensor, end, o.center, r);
    });
  });
}

}  // namespace amr::localization
