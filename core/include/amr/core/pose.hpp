#pragma once

#include "amr/core/vec2.hpp"

namespace amr::core {

/// A planar pose: position [m] and heading [rad] in a fixed frame (map or odom).
struct Pose2 {
  double x = 0.0;    ///< [m]
  double y = 0.0;    ///< [m]
  double yaw = 0.0;  ///< [rad], counter-clockwise from +x; kept in (-pi, pi] by the operations

  constexpr Vec2 position() const noexcept { return {x, y}; }
  friend constexpr bool operator==(const Pose2&, const Pose2&) noexcept = default;
};

/// A planar body velocity.
struct Twist2 {
  double v = 0.0;  ///< linear velocity along the body x axis [m/s]
  double w = 0.0;  ///< angular velocity, counter-clockwise [rad/s]
  friend constexpr bool operator==(const Twist2&, const Twist2&) noexcept = default;
};

/// a ⊕ b: b expressed in a's frame, returned in a's parent frame.
Pose2 compose(const Pose2& a, const Pose2& b) noexcept;
/// The pose p such that compose(a, p) is the identity.
Pose2 inverse(const Pose2& a) noexcept;
/// b expressed in a's frame (inverse(a) ⊕ b).
Pose2 relative(const Pose2& a, const Pose2& b) noexcept;
/// A point given in the pose's frame, returned in the parent frame.
Vec2 transform_point(const Pose2& frame, Vec2 point_in_frame) noexcept;
/// A point given in the parent frame, returned in the pose's frame.
Vec2 inverse_transform_point(const Pose2& frame, Vec2 point_in_parent) noexcept;
/// True when every field is finite (no NaN, no inf).
bool is_finite(const Pose2& pose) noexcept;
bool is_finite(const Twist2& twist) noexcept;

}  // namespace amr::core
