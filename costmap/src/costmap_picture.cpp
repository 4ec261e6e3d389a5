#include "amr/costmap/costmap_picture.hpp"

#include <algorithm>
#include <cmath>

#include "amr/core/cost_values.hpp"
#include "amr/core/lane_rule.hpp"

namespace amr::costmap {

std::array<std::uint8_t, 3> hue(double deg) {
  const double h = std::fmod(deg, 360.0) / 60.0;
  const double x = 1.0 - std::abs(std::fmod(h, 2.0) - 1.0);
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0:
      r = 1;
      g = x;
      break;
    case 1:
      r = x;
      g = 1;
      break;
    case 2:
      g = 1;
      b = x;
      break;
    case 3:
      g = x;
      b = 1;
      break;
    case 4:
      r = x;
      b = 1;
      break;
    default:
      r = 1;
      b = x;
      break;
  }
  return {static_cast<std::uint8_t>(255 * r), static_cast<std::uint8_t>(255 * g),
          static_cast<std::uint8_t>(255 * b)};
}

std::vector<std::uint8_t> costmap_picture(const core::Grid<std::uint8_t>& costs,
                                          const core::Grid<std::uint16_t>& lanes,
                                          const std::vector<core::Region>& regions,
                                          const GrantState& grants, const core::Pose2& pose,
                                          double radius_m) {
  const int w = costs.width();
  const int hh = costs.height();
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(w) * static_cast<std::size_t>(hh) * 3);
  const core::GridGeometry& g = costs.geometry();
  for (int y = 0; y < hh; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::uint8_t c = costs.at({x, y});
      std::array<std::uint8_t, 3> px{};
      if (c == core::kUnknownCost) {
        px = {90, 90, 120};
      } else {
        const auto grey = static_cast<std::uint8_t>(255 - c);
        px = {grey, grey, grey};
      }
      if (lanes.size() == costs.size() && lanes.at({x, y}) <= core::kMaxLanePixel &&
          c < core::kInscribedCost) {
        const auto tint = hue(lanes.at({x, y}) * 0.01);
        for (int k = 0; k < 3; ++k) {
          px[static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(
              (px[static_cast<std::size_t>(k)] + tint[static_cast<std::size_t>(k)]) / 2);
        }
      }
      const core::Vec2 centre = g.cell_center({x, y});
      for (const core::Region& r : regions) {
        const double d = r.hull.signed_distance(centre);
        if (std::abs(d) <= g.resolution_m * 0.75) {
          const bool mine = std::find(grants.held_by_me.begin(), grants.held_by_me.end(), r.id) !=
                            grants.held_by_me.end();
          px = mine ? std::array<std::uint8_t, 3>{0, 200, 0}
                    : std::array<std::uint8_t, 3>{220, 0, 0};
        }
      }
      const std::size_t i = (static_cast<std::size_t>(hh - 1 - y) * static_cast<std::size_t>(w) +
                             static_cast<std::size_t>(x)) *
                            3;
      rgb[i] = px[0];
      rgb[i + 1] = px[1];
      rgb[i + 2] = px[2];
    }
  }
  // The robot: a blue dot with a heading tick.
  for (double s = 0.0; s <= radius_m * 1.5; s += g.resolution_m * 0.5) {
    const auto c =
        g.world_to_cell({pose.x + s * std::cos(pose.yaw), pose.y + s * std::sin(pose.yaw)});
    if (c) {
      const std::size_t i = (static_cast<std::size_t>(hh - 1 - c->y) * static_cast<std::size_t>(w) +
                             static_cast<std::size_t>(c->x)) *
                            3;
      rgb[i] = 0;
      rgb[i + 1] = 60;
      rgb[i + 2] = 255;
    }
  }
  return rgb;
}

}  // namespace amr::costmap
