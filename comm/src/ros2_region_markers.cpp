#include "ros2_region_markers.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string_view>

namespace amr::comm {
namespace {

namespace vis = visualization_msgs::msg::dds_;

std_msgs::msg::dds_::ColorRGBA_ rgba(float r, float g, float b, float a) {
  std_msgs::msg::dds_::ColorRGBA_ c;
  c.r(r);
  c.g(g);
  c.b(b);
  c.a(a);
  return c;
}

/// A marker of the map frame. Stamp 0 ("the latest transform"): the array is transient local
/// and may reach a late rviz2 hours after it was written; with that old stamp rviz2 would need
/// the map -> fixed frame transform of then, which its tf buffer no longer has.
vis::Marker_ base_marker(const std::string& frame_id, const char* ns, std::int32_t id,
                         std::int32_t type) {
  vis::Marker_ m;
  m.header().frame_id(frame_id);
  m.ns(ns);
  m.id(id);
  m.type(type);
  m.action(kMarkerAdd);
  m.pose().orientation().w(1.0);  // rviz2 rejects the all-zero quaternion of a default Pose
  return m;
}

geometry_msgs::msg::dds_::Point_ point(core::Vec2 v) {
  geometry_msgs::msg::dds_::Point_ p;
  p.x(v.x);
  p.y(v.y);
  return p;
}

/// A LINE_STRIP through `vertices` and back to the first, or nothing for fewer than 3.
bool closed_strip(vis::Marker_& m, const std::vector<core::Vec2>& vertices) {
  if (vertices.size() < 3) {
    return false;
  }
  auto& points = m.points();
  points.reserve(vertices.size() + 1);
  for (const auto& v : vertices) {
    points.push_back(point(v));
  }
  points.push_back(point(vertices.front()));
  return true;
}

}  // namespace

RegionShade region_shade(const traffic::RegionStatus* state) noexcept {
  if (state == nullptr || state->holder.empty()) {
    return RegionShade::free;
  }
  if (state->holder_unconfirmed) {
    return RegionShade::unconfirmed;
  }
  return state->holder_lost ? RegionShade::lost : RegionShade::held;
}

std_msgs::msg::dds_::ColorRGBA_ shade_colour(RegionShade shade) noexcept {
  switch (shade) {
    case RegionShade::free:
      return rgba(0.1F, 0.75F, 0.3F, 1.0F);
    case RegionShade::held:
      return rgba(1.0F, 0.55F, 0.0F, 1.0F);
    case RegionShade::lost:
      return rgba(0.9F, 0.1F, 0.1F, 1.0F);
    case RegionShade::unconfirmed:
      return rgba(1.0F, 0.9F, 0.0F, 1.0F);
  }
  return rgba(0.5F, 0.5F, 0.5F, 1.0F);
}

std::string region_label(const std::string& region_id, const traffic::RegionStatus* state) {
  std::string text = region_id;
  text.append(": ");
  if (state == nullptr || state->holder.empty()) {
    text.append("free");
  } else {
    text.append(state->holder);
  }
  if (state != nullptr && !state->queue.empty()) {
    text.append(" | queue: ");
    for (std::size_t i = 0; i < state->queue.size(); ++i) {
      if (i > 0) {
        text.append(", ");
      }
      text.append(state->queue[i]);
    }
  }
  return text;
}

core::Vec2 polygon_centroid(const std::vector<core::Vec2>& vertices) noexcept {
  if (vertices.empty()) {
    return {0.0, 0.0};
  }
  double twice_area = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  double mx = 0.0;
  double my = 0.0;
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const core::Vec2 a = vertices[i];
    const core::Vec2 b = vertices[(i + 1) % vertices.size()];
    const double cross = a.x * b.y - b.x * a.y;
    twice_area += cross;
    cx += (a.x + b.x) * cross;
    cy += (a.y + b.y) * cross;
    mx += a.x;
    my += a.y;
  }
  const auto n = static_cast<double>(vertices.size());
  if (!(std::abs(twice_area) > 1e-12)) {
    return {mx / n, my / n};
  }
  return {cx / (3.0 * twice_area), cy / (3.0 * twice_area)};
}

visualization_msgs::msg::dds_::MarkerArray_ region_markers(
    const std::vector<core::Region>& regions, const std::vector<traffic::RegionStatus>& states,
    const std::string& frame_id) {
  std::map<std::string_view, const traffic::RegionStatus*> by_id;
  for (const auto& s : states) {
    by_id.emplace(s.region_id, &s);
  }
  vis::MarkerArray_ out;
  auto& markers = out.markers();
  markers.reserve(1 + 3 * regions.size());
  vis::Marker_ clear;
  clear.header().frame_id(frame_id);
  clear.action(kMarkerDeleteAll);
  clear.pose().orientation().w(1.0);
  markers.push_back(std::move(clear));
  // Ids are int32 on the wire; a site has tens of regions, more than that would be bad input.
  const std::size_t count =
      std::min(regions.size(), static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()));
  for (std::size_t i = 0; i < count; ++i) {
    const core::Region& region = regions[i];
    const auto id = static_cast<std::int32_t>(i);
    const auto it = by_id.find(region.id);
    const traffic::RegionStatus* state = it == by_id.end() ? nullptr : it->second;
    const auto colour = shade_colour(region_shade(state));
    const auto& hull = region.hull.vertices();

    vis::Marker_ outline = base_marker(frame_id, kRegionsNs, id, kMarkerLineStrip);
    outline.scale().x(kRegionLineWidthM);
    outline.color(colour);
    if (closed_strip(outline, hull)) {
      markers.push_back(std::move(outline));
    }

    if (hull.size() >= 3 && std::isfinite(region.margin_m) && region.margin_m > 0.0) {
      vis::Marker_ margin = base_marker(frame_id, kMarginsNs, id, kMarkerLineStrip);
      margin.scale().x(kMarginLineWidthM);
      margin.color(colour);
      margin.color().a(0.4F);
      if (closed_strip(margin, region.hull.grown(region.margin_m).vertices())) {
        markers.push_back(std::move(margin));
      }
    }

    vis::Marker_ label = base_marker(frame_id, kLabelsNs, id, kMarkerTextViewFacing);
    const core::Vec2 c = polygon_centroid(hull);
    label.pose().position().x(c.x);
    label.pose().position().y(c.y);
    label.scale().z(kLabelHeightM);
    label.color(colour);
    label.text(region_label(region.id, state));
    markers.push_back(std::move(label));
  }
  return out;
}

}  // namespace amr::comm
