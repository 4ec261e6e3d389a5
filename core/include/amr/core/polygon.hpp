#pragma once

#include <span>
#include <vector>

#include "amr/core/result.hpp"
#include "amr/core/vec2.hpp"

namespace amr::core {

/// Axis-aligned bounds [m]; empty when min > max.
struct Bounds2 {
  Vec2 min{1.0, 1.0};
  Vec2 max{0.0, 0.0};
  bool empty() const noexcept { return min.x > max.x || min.y > max.y; }
};

/// Convex hull of a point set (Andrew's monotone chain): counter-clockwise, starting at the
/// lowest-leftmost point, duplicates and collinear points removed. Fewer than three output
/// vertices mean the input was degenerate (empty, one point, or all on a line).
std::vector<Vec2> convex_hull(std::span<const Vec2> points);

/// A convex polygon with at least three non-collinear vertices, counter-clockwise.
/// The paper's region is the convex hull of its configured vertices; its "inflation region"
/// is the same hull grown by a margin (`within_margin`, `grown`).
class ConvexPolygon {
 public:
  /// Builds the convex hull of `points`. Fails (invalid_argument) for non-finite coordinates
  /// or fewer than three distinct points not all on one line.
  static Result<ConvexPolygon> from_points(std::span<const Vec2> points);

  const std::vector<Vec2>& vertices() const noexcept { return vertices_; }

  /// True when p is inside or on the boundary (within `tolerance_m`).
  bool contains(Vec2 p, double tolerance_m = 1e-9) const noexcept;

  /// Euclidean distance [m] from p to the boundary: negative inside, positive outside.
  double signed_distance(Vec2 p) const noexcept;

  /// True when p lies in the polygon grown by `margin_m` (the exact Minkowski sum with a
  /// disc of that radius, rounded corners included).
  bool within_margin(Vec2 p, double margin_m) const noexcept {
    return signed_distance(p) <= margin_m;
  }

  /// A convex polygon that contains the exact grown region and deviates from it by at most
  /// margin_m * (1 / cos(pi / (2 * arc_segments)) - 1): each corner's arc is approximated by
  /// `arc_segments` edges tangent-circumscribed to it. margin_m must be >= 0.
  ConvexPolygon grown(double margin_m, int arc_segments = 8) const;

  double area() const noexcept;
  Bounds2 bounds() const noexcept;

 private:
  explicit ConvexPolygon(std::vector<Vec2> vertices) : vertices_(std::move(vertices)) {}
  std::vector<Vec2> vertices_;
};

/// Distance [m] from p to the segment [a, b].
double distance_to_segment(Vec2 p, Vec2 a, Vec2 b) noexcept;

}  // namespace amr::core
