#include "amr/costmap/region_layer.hpp"

#include <cmath>
#include <set>

#include "amr/config/config_error.hpp"
#include "amr/config/regions_config.hpp"

namespace amr::costmap {

core::Status RegionLayer::set_regions(std::vector<core::Region> regions, core::Nanoseconds stamp) {
  std::set<std::string> ids;
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const core::Region& r = regions[i];
    const std::string where = "regions[" + std::to_string(i) + "]";
    if (r.id.empty()) {
      return core::make_error(core::ErrorCode::invalid_argument, where + ".id: empty");
    }
    if (!ids.insert(r.id).second) {
      return core::make_error(core::ErrorCode::invalid_argument,
                              where + ".id: '" + r.id + "' appears twice");
    }
    if (!std::isfinite(r.margin_m) || r.margin_m < 0.0) {
      return core::make_error(core::ErrorCode::invalid_argument,
                              where + " (" + r.id + ").margin: expected a number >= 0, got " +
                                  std::to_string(r.margin_m));
    }
    if (r.hull.vertices().size() < 3 || !(r.hull.area() > 1e-9)) {
      return core::make_error(core::ErrorCode::invalid_argument,
                              where + " (" + r.id +
                                  ").polygon: expected at least 3 distinct vertices spanning "
                                  "an area (degenerate hull)");
    }
  }
  Regions& slot = regions_.back();
  slot.list = std::move(regions);
  slot.stamp = stamp;
  regions_.publish();
  notify();
  return {};
}

core::Status RegionLayer::load_regions(const std::filesystem::path& file, double default_margin_m,
                                       core::Nanoseconds stamp) {
  try {
    return set_regions(config::load_regions_file(file, default_margin_m), stamp);
  } catch (const config::ConfigError& e) {
    return core::make_error(core::ErrorCode::parse_error, e.what());
  }
}

core::Status RegionLayer::set_grants(GrantState grants) {
  GrantState& slot = grants_.back();
  slot = std::move(grants);
  grants_.publish();
  notify();
  return {};
}

bool RegionLayer::held_by_me(const std::string& id) const noexcept {
  for (const std::string& held : grants_.front().held_by_me) {
    if (held == id) {
      return true;
    }
  }
  return false;
}

void RegionLayer::update_bounds(const UpdateContext& ctx, CellWindow& bounds) {
  const CellWindow all = CellWindow::full(grid_.width(), grid_.height());
  if (regions_.fetch()) {
    mark_dirty(all);
    note_input(regions_.front().stamp);
  }
  if (grants_.fetch()) {
    mark_dirty(all);
    note_input(grants_.front().stamp);
  }
  if (!ctx.window.same_as(last_window_)) {
    last_window_ = ctx.window;
    mark_dirty(all);
  }
  report_dirty(bounds);
}

void RegionLayer::update_costs(const UpdateContext& ctx, const CellWindow& /*window*/) {
  const CellWindow dirty = take_dirty();
  if (dirty.empty()) {
    return;
  }
  grid_.fill(dirty, 0);
  const core::GridGeometry& g = ctx.window;
  for (const core::Region& r : regions_.front().list) {
    if (held_by_me(r.id)) {
      continue;
    }
    // Cell box of the hull: its corners' cells (the window may be rotated w.r.t. the map).
    const core::Bounds2 b = r.hull.bounds();
    CellWindow box{};
    for (const core::Vec2 corner :
         {b.min, b.max, core::Vec2{b.min.x, b.max.y}, core::Vec2{b.max.x, b.min.y}}) {
      const core::Vec2 c = g.world_to_grid(corner);
      if (!(std::abs(c.x) < 1e8 && std::abs(c.y) < 1e8)) {
        continue;
      }
      const int cx = static_cast<int>(std::floor(c.x));
      const int cy = static_cast<int>(std::floor(c.y));
      box = box.united({cx - 1, cy - 1, cx + 2, cy + 2});
    }
    box = box.intersected(dirty);
    for (int y = box.y0; y < box.y1; ++y) {
      for (int x = box.x0; x < box.x1; ++x) {
        if (r.hull.contains(g.cell_center({x, y}))) {
          grid_.at(x, y) = core::kLethalCost;
        }
      }
    }
  }
}

}  // namespace amr::costmap
