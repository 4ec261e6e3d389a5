#include "amr/core/pose.hpp"

#include <cmath>

#include "amr/core/angles.hpp"

namespace amr::core {

Pose2 compose(const Pose2& a, const Pose2& b) noexcept {
  const double c = std::cos(a.yaw);
  const double s = std::sin(a.yaw);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, normalize_angle(a.yaw + b.yaw)};
}

Pose2 inverse(const Pose2& a) noexcept {
  const double c = std::cos(a.yaw);
  const double s = std::sin(a.yaw);
  return {-c * a.x - s * a.y, s * a.x - c * a.y, normalize_angle(-a.yaw)};
}

Pose2 relative(const Pose2& a, const Pose2& b) noexcept {
  return compose(inverse(a), b);
}

Vec2 transform_point(const Pose2& frame, Vec2 point_in_frame) noexcept {
  const double c = std::cos(frame.yaw);
  const double s = std::sin(frame.yaw);
  return {frame.x + c * point_in_frame.x - s * point_in_frame.y,
          frame.y + s * point_in_frame.x + c * point_in_frame.y};
}

Vec2 inverse_transform_point(const Pose2& frame, Vec2 point_in_parent) noexcept {
  const double c = std::cos(frame.yaw);
  const double s = std::sin(frame.yaw);
  const double dx = point_in_parent.x - frame.x;
  const double dy = point_in_parent.y - frame.y;
  return {c * dx + s * dy, -s * dx + c * dy};
}

bool is_finite(const Pose2& pose) noexcept {
  return std::isfinite(pose.x) && std::isfinite(pose.y) && std::isfinite(pose.yaw);
}

bool is_finite(const Twist2& twist) noexcept {
  return std::isfinite(twist.v) && std::isfinite(twist.w);
}

}  // namespace amr::core
