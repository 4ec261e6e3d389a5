#pragma once

#include <optional>
#include <string>
#include <vector>

#include "amr/core/polygon.hpp"

namespace amr::core {

/// An exclusive region (the paper's region filter): the convex hull of its configured
/// vertices, held by at most one robot at a time. Its "inflation region" is the hull grown by
/// `margin_m`: a robot asks for the ticket when its centre enters it and releases the ticket
/// when its centre leaves it.
struct Region {
  std::string id;
  ConvexPolygon hull;
  double margin_m = 0.5;          ///< [m] >= 0
  std::vector<Vec2> wait_points;  ///< optional places to wait for the ticket [m]

  bool contains(Vec2 p) const noexcept { return hull.contains(p); }
  bool in_inflation_region(Vec2 p) const noexcept { return hull.within_margin(p, margin_m); }
};

/// Default margin when a region file gives none: robot radius + 0.2 m (DESIGN.md).
constexpr double default_region_margin_m(double robot_radius_m) noexcept {
  return robot_radius_m + 0.2;
}

}  // namespace amr::core
