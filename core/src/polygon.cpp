#include "amr/core/polygon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "amr/core/angles.hpp"

namespace amr::core {

namespace {

double turn(Vec2 o, Vec2 a, Vec2 b) noexcept {
  return cross(a - o, b - o);
}

}  // namespace

std::vector<Vec2> convex_hull(std::span<const Vec2> points) {
  std::vector<Vec2> sorted(points.begin(), points.end());
  std::sort(sorted.begin(), sorted.end(),
            [](Vec2 a, Vec2 b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  if (sorted.size() < 3) {
    return sorted;
  }
  std::vector<Vec2> hull(2 * sorted.size());
  std::size_t k = 0;
  // Lower hull then upper hull; "<= 0" drops collinear points.
  for (const Vec2 p : sorted) {
    while (k >= 2 && turn(hull[k - 2], hull[k - 1], p) <= 0.0) {
      --k;
    }
    hull[k++] = p;
  }
  const std::size_t lower = k + 1;
  for (auto it = sorted.rbegin() + 1; it != sorted.rend(); ++it) {
    while (k >= lower && turn(hull[k - 2], hull[k - 1], *it) <= 0.0) {
      --k;
    }
    hull[k++] = *it;
  }
  hull.resize(k - 1);  // the last point repeats the first
  return hull;
}

Result<ConvexPolygon> ConvexPolygon::from_points(std::span<const Vec2> points) {
  for (const Vec2 p : points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
      return make_error(ErrorCode::invalid_argument, "polygon vertex is not finite");
    }
  }
  std::vector<Vec2> hull = convex_hull(points);
  if (hull.size() < 3) {
    return make_error(ErrorCode::invalid_argument,
                      "polygon needs at least 3 distinct vertices not all on one line, got " +
                          std::to_string(points.size()) + " vertices spanning no area");
  }
  return ConvexPolygon(std::move(hull));
}

bool ConvexPolygon::contains(Vec2 p, double tolerance_m) const noexcept {
  const std::size_t n = vertices_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = vertices_[i];
    const Vec2 b = vertices_[(i + 1) % n];
    const Vec2 edge = b - a;
    // Signed distance of p to the edge line, positive to the left (inside for CCW).
    if (cross(edge, p - a) / norm(edge) < -tolerance_m) {
      return false;
    }
  }
  return true;
}

double distance_to_segment(Vec2 p, Vec2 a, Vec2 b) noexcept {
  const Vec2 ab = b - a;
  const double len2 = dot(ab, ab);
  const double t = len2 > 0.0 ? std::clamp(dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  return distance(p, a + t * ab);
}

double ConvexPolygon::signed_distance(Vec2 p) const noexcept {
  const std::size_t n = vertices_.size();
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    best = std::min(best, distance_to_segment(p, vertices_[i], vertices_[(i + 1) % n]));
  }
  return contains(p, 0.0) ? -best : best;
}

ConvexPolygon ConvexPolygon::grown(double margin_m, int arc_segments) const {
  if (margin_m <= 0.0) {
    return *this;
  }
  arc_segments = std::max(arc_segments, 1);
  const std::size_t n = vertices_.size();
  std::vector<Vec2> out;
  out.reserve(n * static_cast<std::size_t>(arc_segments + 1));
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 prev = vertices_[(i + n - 1) % n];
    const Vec2 v = vertices_[i];
    const Vec2 next = vertices_[(i + 1) % n];
    // Outward normals of the incoming and outgoing edges (CCW polygon: normal is right side).
    const Vec2 in = v - prev;
    const Vec2 outgoing = next - v;
    const double a0 = std::atan2(-in.x, in.y);
    double a1 = std::atan2(-outgoing.x, outgoing.y);
    while (a1 < a0) {
      a1 += kTwoPi;
    }
    const double step = (a1 - a0) / arc_segments;
    // Vertices of a polygon circumscribed about the arc: tangents at the sample angles meet at
    // radius margin / cos(step / 2) midway between them; the end points lie on the arc.
    out.push_back(v + margin_m * Vec2{std::cos(a0), std::sin(a0)});
    const double r_mid = margin_m / std::cos(step / 2.0);
    for (int k = 0; k < arc_segments; ++k) {
      const double a = a0 + (k + 0.5) * step;
      out.push_back(v + r_mid * Vec2{std::cos(a), std::sin(a)});
    }
    out.push_back(v + margin_m * Vec2{std::cos(a1), std::sin(a1)});
  }
  return ConvexPolygon(convex_hull(out));
}

double ConvexPolygon::area() const noexcept {
  double twice = 0.0;
  const std::size_t n = vertices_.size();
  for (std::size_t i = 0; i < n; ++i) {
    twice += cross(vertices_[i], vertices_[(i + 1) % n]);
  }
  return 0.5 * twice;
}

Bounds2 ConvexPolygon::bounds() const noexcept {
  Bounds2 b{vertices_.front(), vertices_.front()};
  for (const Vec2 v : vertices_) {
    b.min = {std::min(b.min.x, v.x), std::min(b.min.y, v.y)};
    b.max = {std::max(b.max.x, v.x), std::max(b.max.y, v.y)};
  }
  return b;
}

}  // namespace amr::core
