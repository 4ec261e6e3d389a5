#pragma once

#include <cmath>

namespace amr::core {

/// A point or vector in the plane [m].
struct Vec2 {
  double x = 0.0;  ///< [m]
  double y = 0.0;  ///< [m]

  friend constexpr Vec2 operator+(Vec2 a, Vec2 b) noexcept { return {a.x + b.x, a.y + b.y}; }
  friend constexpr Vec2 operator-(Vec2 a, Vec2 b) noexcept { return {a.x - b.x, a.y - b.y}; }
  friend constexpr Vec2 operator*(double s, Vec2 a) noexcept { return {s * a.x, s * a.y}; }
  friend constexpr bool operator==(Vec2 a, Vec2 b) noexcept = default;
};

constexpr double dot(Vec2 a, Vec2 b) noexcept {
  return a.x * b.x + a.y * b.y;
}
/// z-component of the 3D cross product: > 0 when b is counter-clockwise of a.
constexpr double cross(Vec2 a, Vec2 b) noexcept {
  return a.x * b.y - a.y * b.x;
}
inline double norm(Vec2 a) noexcept {
  return std::hypot(a.x, a.y);
}
inline double distance(Vec2 a, Vec2 b) noexcept {
  return norm(a - b);
}

}  // namespace amr::core
