#include "amr/sim/warehouse_layout.hpp"

#include <array>
#include <cmath>

#include "amr/core/angles.hpp"
#include "amr/core/cost_values.hpp"
#include "amr/core/lane_rule.hpp"
#include "amr/costmap/mask_render.hpp"

namespace amr::sim {

namespace {

constexpr double kResolutionM = 0.05;   // [m / cell] as a SLAM map of a warehouse would be
constexpr double kRegionMarginM = 0.5;  // [m] robot radius 0.3 + 0.2 (DESIGN.md default)

// Corners [m] of an axis-aligned box.
struct Box {
  double x0, y0, x1, y1;
};

/// Draws a site on cells of kResolutionM: everything is wall until carved free.
class Canvas {
 public:
  Canvas(double width_m, double height_m) {
    const core::GridGeometry g{static_cast<int>(std::lround(width_m / kResolutionM)),
                               static_cast<int>(std::lround(height_m / kResolutionM)),
                               kResolutionM,
                               {0.0, 0.0, 0.0}};
    site_.occupancy = core::Grid<std::uint8_t>(g, core::kLethalCost);
  }

  void carve(Box b) { fill(site_.occupancy, b, core::kFreeCost); }
  void block(Box b) { fill(site_.occupancy, b, core::kLethalCost); }
  void keep_out(Box b) {
    if (!site_.keep_out) {
      site_.keep_out.emplace(site_.occupancy.geometry(), core::kFreeCost);
    }
    fill(*site_.keep_out, b, core::kLethalCost);
  }
  void lane(std::vector<core::Vec2> polyline, double width_m) {
    if (!site_.lanes) {
      site_.lanes.emplace(site_.occupancy.geometry(), core::kNoLane);
    }
    costmap::draw_lane_polyline(*site_.lanes, polyline, width_m);
  }
  void region(std::string id, Box b, std::vector<core::Vec2> wait_points) {
    const std::vector<core::Vec2> v{{b.x0, b.y0}, {b.x1, b.y0}, {b.x1, b.y1}, {b.x0, b.y1}};
    site_.regions.push_back({std::move(id), core::ConvexPolygon::from_points(v).value(),
                             kRegionMarginM, std::move(wait_points)});
  }
  Site& site() { return site_; }

 private:
  template <class T>
  static void fill(core::Grid<T>& g, Box b, T value) {
    const std::vector<core::Vec2> v{{b.x0, b.y0}, {b.x1, b.y0}, {b.x1, b.y1}, {b.x0, b.y1}};
    costmap::fill_polygon<T>(g, v, value);
  }
  Site site_;
};

core::Status unsupported(LayoutKind kind, std::string_view feature) {
  return core::make_error(core::ErrorCode::invalid_argument,
                          "layout " + std::string(to_string(kind)) + " cannot have " +
                              std::string(feature) + " (see docs/fleet-suite.md)");
}

/// Resolves the features against a layout's defaults and what it can draw.
struct Resolved {
  bool lanes = false;
  bool keep_out = false;
  bool regions = false;
  bool wait_points = false;
};

core::Result<Resolved> resolve(LayoutKind kind, const LayoutFeatures& f, Resolved defaults,
                               Resolved possible) {
  Resolved r;
  const auto pick = [&](const std::optional<bool>& asked, bool def, bool can, std::string_view name,
                        bool& out) -> core::Status {
    out = asked.value_or(def);
    if (out && !can) {
      return unsupported(kind, name);
    }
    return {};
  };
  if (auto s = pick(f.lanes, defaults.lanes, possible.lanes, "lanes", r.lanes); !s) {
    return s.error();
  }
  if (auto s = pick(f.keep_out, defaults.keep_out, possible.keep_out, "a keep-out", r.keep_out);
      !s) {
    return s.error();
  }
  if (auto s = pick(f.regions, defaults.regions, possible.regions, "regions", r.regions); !s) {
    return s.error();
  }
  if (auto s = pick(f.wait_points, defaults.wait_points && r.regions, possible.wait_points,
                    "wait points", r.wait_points);
      !s) {
    return s.error();
  }
  if (r.wait_points && !r.regions) {
    return core::make_error(
        core::ErrorCode::invalid_argument,
        "wait points need regions (layout " + std::string(to_string(kind)) + " with regions off)");
  }
  return r;
}

// Rack rows: racks [x0, x1] at the given y bands, aisles between them; the racks' ends leave
// cross aisles. Returns the aisle centre lines' y [m].
std::vector<double> racks(Canvas& c, double x0, double x1, const std::vector<double>& rack_y0,
                          double depth_m) {
  std::vector<double> aisle_y;
  for (std::size_t i = 0; i < rack_y0.size(); ++i) {
    c.block({x0, rack_y0[i], x1, rack_y0[i] + depth_m});
    if (i + 1 < rack_y0.size()) {
      aisle_y.push_back(0.5 * (rack_y0[i] + depth_m + rack_y0[i + 1]));
    }
  }
  return aisle_y;
}

// One-way aisles alternating +x, -x, ... from the first; the lane direction [rad] of each.
std::vector<double> one_way_aisles(Canvas& c, double x0, double x1,
                                   const std::vector<double>& aisle_y, double width_m) {
  std::vector<double> dirs;
  for (std::size_t i = 0; i < aisle_y.size(); ++i) {
    const bool east = i % 2 == 0;
    const core::Vec2 a{x0, aisle_y[i]};
    const core::Vec2 b{x1, aisle_y[i]};
    c.lane(east ? std::vector<core::Vec2>{a, b} : std::vector<core::Vec2>{b, a}, width_m);
    dirs.push_back(east ? 0.0 : M_PI);
  }
  return dirs;
}

core::Result<Site> aisles(const LayoutFeatures& features) {
  auto f = resolve(LayoutKind::aisles, features, {}, {true, true, true, true});
  if (!f) {
    return f.error();
  }
  Canvas c(18.0, 13.0);
  c.carve({0.1, 0.1, 17.9, 12.9});
  const auto aisle_y = racks(c, 4.0, 14.0, {2.2, 4.8, 7.4, 10.0}, 0.8);  // aisles 1.8 m
  std::vector<double> dirs(aisle_y.size(), 0.0);
  if (f->lanes) {
    dirs = one_way_aisles(c, 4.0, 14.0, aisle_y, 1.8);
  }
  const bool middle_region = f->regions;
  if (middle_region) {
    std::vector<core::Vec2> wait;
    if (f->wait_points) {
      wait = {{2.6, 4.6}, {2.6, 8.4}, {15.4, 4.6}, {15.4, 8.4}};
    }
    c.region("aisle_2", {4.0, 5.6, 14.0, 7.4}, wait);
  }
  if (f->keep_out) {
    c.keep_out({1.8, 9.8, 2.8, 10.8});
  }
  Site& s = c.site();
  for (double y : {1.2, 3.4, 5.6, 7.8, 10.0, 12.2}) {
    s.homes.push_back({1.0, y, 0.0});
    s.homes.push_back({17.0, y, M_PI});
  }
  for (std::size_t i = 0; i < aisle_y.size(); ++i) {
    if (middle_region && i == 1) {
      continue;  // parking in the exclusive aisle would hold it
    }
    for (double x : {6.0, 9.0, 12.0}) {
      s.stations.push_back({x, aisle_y[i], dirs[i]});
    }
  }
  for (double x : {6.0, 9.0, 12.0}) {
    s.stations.push_back({x, 1.15, 0.0});
    s.stations.push_back({x, 11.85, M_PI});
  }
  return std::move(s);
}

core::Result<Site> loop(const LayoutFeatures& features) {
  auto f =
      resolve(LayoutKind::loop, features, {true, true, false, false}, {true, true, false, false});
  if (!f) {
    return f.error();
  }
  Canvas c(14.8, 9.0);
  c.carve({0.1, 0.1, 14.7, 8.9});
  c.block({2.5, 2.5, 12.3, 6.5});  // the rack block; the ring round it is 2.4 m wide
  if (f->lanes) {
    // Counter-clockwise: each side's cells take their nearest segment's direction, so the
    // corners turn by 90 degrees along their diagonal.
    c.lane({{1.3, 1.3}, {13.5, 1.3}, {13.5, 7.7}, {1.3, 7.7}, {1.3, 1.3}}, 2.4);
  }
  if (f->keep_out) {
    c.keep_out({7.0, 8.0, 7.8, 8.9});
  }
  Site& s = c.site();
  const double east = 0.0;
  const double north = M_PI / 2;
  const double west = M_PI;
  const double south = -M_PI / 2;
  // Homes along the outer wall, stations on the ring's middle between them.
  for (double x : {3.5, 6.0, 8.5, 11.0}) {
    s.homes.push_back({x, 0.7, east});
  }
  for (double x : {3.5, 5.5, 10.0, 12.0}) {
    s.homes.push_back({x, 8.3, west});
  }
  for (double y : {3.5, 5.5}) {
    s.homes.push_back({0.7, y, south});
    s.homes.push_back({14.1, y, north});
  }
  for (double x : {4.75, 7.25, 9.75}) {
    s.stations.push_back({x, 1.3, east});
  }
  for (double x : {4.5, 8.5, 11.0}) {
    s.stations.push_back({x, 7.7, west});
  }
  s.stations.push_back({13.5, 4.5, north});
  s.stations.push_back({1.3, 4.5, south});
  return std::move(s);
}

// Four-fold symmetric about (8, 8): a point turned by k quarter turns.
core::Pose2 quarter_turns(core::Pose2 p, int k) {
  for (int i = 0; i < k; ++i) {
    p = {16.0 - p.y, p.x, p.yaw + M_PI / 2};
  }
  return {p.x, p.y, core::normalize_angle(p.yaw)};
}

core::Result<Site> junction(const LayoutFeatures& features) {
  auto f = resolve(LayoutKind::junction, features, {false, false, true, false},
                   {false, false, true, true});
  if (!f) {
    return f.error();
  }
  Canvas c(16.0, 16.0);
  std::vector<core::Vec2> wait;
  for (int k = 0; k < 4; ++k) {
    // The east arm and an alcove beside it, turned to each side.
    const auto a = quarter_turns({9.2, 6.8, 0.0}, k);
    const auto b = quarter_turns({15.9, 9.2, 0.0}, k);
    c.carve({std::min(a.x, b.x), std::min(a.y, b.y), std::max(a.x, b.x), std::max(a.y, b.y)});
    const auto p = quarter_turns({10.0, 5.4, 0.0}, k);
    const auto q = quarter_turns({11.4, 6.9, 0.0}, k);
    c.carve({std::min(p.x, q.x), std::min(p.y, q.y), std::max(p.x, q.x), std::max(p.y, q.y)});
    wait.push_back(quarter_turns({10.7, 6.0, 0.0}, k).position());
  }
  c.carve({6.8, 6.8, 9.2, 9.2});
  if (f->regions) {
    c.region("junction", {6.8, 6.8, 9.2, 9.2}, f->wait_points ? wait : std::vector<core::Vec2>{});
  }
  Site& s = c.site();
  s.symmetric = true;
  // Robot i: arm i % 4, slot i / 4; it visits the station opposite its home.
  const std::array<core::Pose2, 2> home{{{15.0, 7.4, M_PI}, {13.4, 7.4, M_PI}}};
  const std::array<core::Pose2, 2> station{{{15.0, 8.6, M_PI}, {13.4, 8.6, M_PI}}};
  for (int i = 0; i < 8; ++i) {
    s.homes.push_back(quarter_turns(home[static_cast<std::size_t>(i / 4)], i % 4));
    s.stations.push_back(quarter_turns(station[static_cast<std::size_t>(i / 4)], (i % 4 + 2) % 4));
  }
  return std::move(s);
}

core::Result<Site> corridor(const LayoutFeatures& features, std::uint64_t seed) {
  auto f = resolve(LayoutKind::corridor, features, {false, false, true, false},
                   {false, false, true, true});
  if (!f) {
    return f.error();
  }
  const double width = 0.9 + 0.1 * static_cast<double>(seed % 4);  // 0.9 .. 1.2 m
  Canvas c(17.0, 8.0);
  c.carve({0.1, 0.1, 6.5, 7.9});
  c.carve({10.5, 0.1, 16.9, 7.9});
  const Box passage{6.5, 4.0 - width / 2, 10.5, 4.0 + width / 2};
  c.carve(passage);
  if (f->regions) {
    std::vector<core::Vec2> wait;
    if (f->wait_points) {
      wait = {{5.0, 2.0}, {5.0, 6.0}, {12.0, 2.0}, {12.0, 6.0}};
    }
    c.region("corridor", passage, wait);
  }
  Site& s = c.site();
  for (double y : {1.0, 2.6, 4.2, 5.8, 7.2}) {
    s.homes.push_back({1.0, y, 0.0});
    s.homes.push_back({16.0, y, M_PI});
  }
  for (double y : {1.5, 4.0, 6.5}) {
    s.stations.push_back({3.5, y, M_PI});
    s.stations.push_back({13.5, y, 0.0});
  }
  return std::move(s);
}

core::Result<Site> mixed(const LayoutFeatures& features) {
  auto f = resolve(LayoutKind::mixed, features, {true, true, true, true}, {true, true, true, true});
  if (!f) {
    return f.error();
  }
  Canvas c(22.0, 14.0);
  c.carve({0.1, 0.1, 14.0, 13.9});
  c.carve({17.0, 3.5, 21.9, 10.5});
  const Box door{14.0, 6.4, 17.0, 7.6};  // 1.2 m
  c.carve(door);
  const auto aisle_y = racks(c, 3.0, 10.0, {2.4, 5.2, 8.0, 10.8}, 0.8);  // aisles 2.0 m
  std::vector<double> dirs(aisle_y.size(), 0.0);
  if (f->lanes) {
    dirs = one_way_aisles(c, 3.0, 10.0, aisle_y, 2.0);
  }
  if (f->keep_out) {
    c.keep_out({11.5, 1.0, 12.5, 2.0});
  }
  if (f->regions) {
    std::vector<core::Vec2> wait;
    if (f->wait_points) {
      wait = {{13.0, 5.0}, {13.0, 9.0}, {18.2, 5.0}, {18.2, 9.0}};
    }
    c.region("door", door, wait);
  }
  Site& s = c.site();
  for (double y : {1.2, 3.4, 5.6, 7.8, 10.0, 12.2}) {
    s.homes.push_back({1.0, y, 0.0});
  }
  for (double y : {4.5, 6.0, 8.0, 9.5}) {
    s.homes.push_back({21.0, y, M_PI});
  }
  for (std::size_t i = 0; i < aisle_y.size(); ++i) {
    for (double x : {5.0, 8.0}) {
      s.stations.push_back({x, aisle_y[i], dirs[i]});
    }
  }
  for (double y : {4.0, 10.0, 12.5}) {
    s.stations.push_back({12.0, y, 0.0});
  }
  s.stations.push_back({19.5, 6.0, 0.0});
  s.stations.push_back({19.5, 8.5, 0.0});
  return std::move(s);
}

}  // namespace

std::string_view to_string(LayoutKind kind) noexcept {
  switch (kind) {
    case LayoutKind::aisles:
      return "aisles";
    case LayoutKind::loop:
      return "loop";
    case LayoutKind::junction:
      return "junction";
    case LayoutKind::corridor:
      return "corridor";
    case LayoutKind::mixed:
      return "mixed";
  }
  return "?";
}

std::optional<LayoutKind> parse_layout(std::string_view name) noexcept {
  for (LayoutKind k : {LayoutKind::aisles, LayoutKind::loop, LayoutKind::junction,
                       LayoutKind::corridor, LayoutKind::mixed}) {
    if (to_string(k) == name) {
      return k;
    }
  }
  return std::nullopt;
}

core::Result<Site> build_layout(LayoutKind kind, const LayoutFeatures& features,
                                std::uint64_t seed) {
  switch (kind) {
    case LayoutKind::aisles:
      return aisles(features);
    case LayoutKind::loop:
      return loop(features);
    case LayoutKind::junction:
      return junction(features);
    case LayoutKind::corridor:
      return corridor(features, seed);
    case LayoutKind::mixed:
      return mixed(features);
  }
  return core::make_error(core::ErrorCode::invalid_argument, "unknown layout");
}

}  // namespace amr::sim
