// The global planner's output stage: smoothing the A* cell path into straight segments that
// never cross a higher cost than the cells they replace, sampling poses, and marking where the
// route enters regions the robot does not hold.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "amr/core/angles.hpp"
#include "amr/core/cost_values.hpp"
#include "amr/planning/global_planner.hpp"

namespace amr::planning {

namespace {

/// Visits every cell the segment between two cell centres touches (a supercover line: at an
/// exact corner crossing both side cells are visited). Stops early when `visit` returns false.
template <class Visit>
bool walk_line(core::Cell a, core::Cell b, Visit&& visit) {
  const int nx = std::abs(b.x - a.x);
  const int ny = std::abs(b.y - a.y);
  const int sx = b.x > a.x ? 1 : -1;
  const int sy = b.y > a.y ? 1 : -1;
  core::Cell c = a;
  if (!visit(c)) {
    return false;
  }
  int ix = 0;
  int iy = 0;
  while (ix < nx || iy < ny) {
    const long long decision =
        static_cast<long long>(1 + 2 * ix) * ny - static_cast<long long>(1 + 2 * iy) * nx;
    if (decision == 0) {
      if (!visit(core::Cell{c.x + sx, c.y}) || !visit(core::Cell{c.x, c.y + sy})) {
        return false;
      }
      c.x += sx;
      c.y += sy;
      ++ix;
      ++iy;
    } else if (decision < 0) {
      c.x += sx;
      ++ix;
    } else {
      c.y += sy;
      ++iy;
    }
    if (!visit(c)) {
      return false;
    }
  }
  return true;
}

}  // namespace

bool GlobalPlanner::line_ok(const PlanRequest& request, std::uint32_t from_cell,
                            std::uint32_t to_cell, int max_cost) const noexcept {
  const core::Grid<std::uint8_t>& costs = *request.costs;
  const core::GridGeometry& geo = costs.geometry();
  const core::Cell a = geo.cell_of_index(from_cell);
  const core::Cell b = geo.cell_of_index(to_cell);
  const core::Vec2 wa = geo.cell_center(a);
  const core::Vec2 wb = geo.cell_center(b);
  const double yaw = std::atan2(wb.y - wa.y, wb.x - wa.x);
  const bool lanes = params_.lane_aware && request.lanes != nullptr;
  return walk_line(a, b, [&](core::Cell c) {
    if (!geo.in_bounds(c)) {
      return false;
    }
    const auto index = static_cast<std::uint32_t>(geo.index(c));
    const int cost = cell_cost(costs, index);
    if (cost == std::numeric_limits<int>::max() || cost > max_cost) {
      return false;
    }
    if (lanes) {
      const int lane = core::lane_pixel_cost(yaw, (*request.lanes)[index], params_.lane_rule);
      if (lane >= params_.lethal_cost || lane > max_cost) {
        return false;
      }
    }
    return true;
  });
}

void GlobalPlanner::smooth_and_emit(const PlanRequest& request, GlobalPlan& out) {
  const std::size_t last = out.grid_path.size() - 1;
  waypoints_.clear();
  waypoints_.push_back(0);
  std::size_t i = 0;
  while (i < last) {
    std::size_t best = i + 1;
    int span_max = effective_[i + 1];
    const std::size_t limit =
        std::min(last, i + static_cast<std::size_t>(std::max(params_.max_shortcut_cells, 2)));
    for (std::size_t j = i + 2; j <= limit; ++j) {
      span_max = std::max(span_max, static_cast<int>(effective_[j]));
      if (!line_ok(request, out.grid_path[i], out.grid_path[j], span_max)) {
        break;
      }
      best = j;
    }
    waypoints_.push_back(best);
    i = best;
  }

  const core::GridGeometry& geo = request.costs->geometry();
  const double res = geo.resolution_m;
  for (std::size_t w = 0; w + 1 < waypoints_.size(); ++w) {
    const core::Vec2 a = geo.cell_center(geo.cell_of_index(out.grid_path[waypoints_[w]]));
    const core::Vec2 b = geo.cell_center(geo.cell_of_index(out.grid_path[waypoints_[w + 1]]));
    const double length = core::distance(a, b);
    const double yaw = std::atan2(b.y - a.y, b.x - a.x);
    const auto steps = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(length / res)));
    for (std::size_t s = 0; s < steps; ++s) {
      const double t = static_cast<double>(s) / static_cast<double>(steps);
      out.poses.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), yaw});
    }
  }
  out.poses.push_back(request.goal);
  out.poses.front().x = request.start.x;
  out.poses.front().y = request.start.y;
  if (out.poses.size() == 1) {
    out.poses.front().yaw = request.goal.yaw;
  }
}

void GlobalPlanner::emit_grid_path(const PlanRequest& request, GlobalPlan& out) {
  const core::GridGeometry& geo = request.costs->geometry();
  for (std::size_t k = 0; k + 1 < out.grid_path.size(); ++k) {
    const core::Vec2 a = geo.cell_center(geo.cell_of_index(out.grid_path[k]));
    const core::Vec2 b = geo.cell_center(geo.cell_of_index(out.grid_path[k + 1]));
    out.poses.push_back({a.x, a.y, std::atan2(b.y - a.y, b.x - a.x)});
  }
  out.poses.push_back(request.goal);
  out.poses.front().x = request.start.x;
  out.poses.front().y = request.start.y;
}

void GlobalPlanner::side_wait_spot(const PlanRequest& request, const core::Region& region,
                                   const GlobalPlan& plan, RegionStop& stop) const {
  // Beside the path before the stop point: perpendicular offsets of one body width and a
  // little more, on either side, walking back along the path up to 3 m. The spot and the
  // straight way to it from the path must be traversable, and it must keep the stop
  // clearance from this region and stay out of every other region's inflation region.
  const core::Grid<std::uint8_t>& costs = *request.costs;
  const double res = costs.resolution_m();
  const double clearance = region.margin_m + params_.region_stop_distance_m;
  const auto traversable = [&](core::Vec2 p) {
    const auto c = costs.value_at(p);
    return c && *c < params_.lethal_cost && *c != core::kUnknownCost;
  };
  const auto free_way = [&](core::Vec2 a, core::Vec2 b) {
    const int n = std::max(1, static_cast<int>(std::ceil(core::distance(a, b) / (0.5 * res))));
    for (int i = 0; i <= n; ++i) {
      if (!traversable(a + (static_cast<double>(i) / n) * (b - a))) {
        return false;
      }
    }
    return true;
  };
  const auto outside_regions = [&](core::Vec2 p) {
    if (region.hull.signed_distance(p) < clearance) {
      return false;
    }
    for (const RegionView& other : request.regions) {
      if (other.region != nullptr && other.region != &region &&
          other.region->in_inflation_region(p)) {
        return false;
      }
    }
    return true;
  };
  double walked = 0.0;
  for (std::size_t k = stop.stop_index + 1; k-- > 0 && walked <= 3.0;) {
    if (k + 1 < plan.poses.size() && k < stop.stop_index) {
      walked += core::distance(plan.poses[k].position(), plan.poses[k + 1].position());
    }
    const core::Pose2& on_axis = plan.poses[k];
    const core::Vec2 normal{-std::sin(on_axis.yaw), std::cos(on_axis.yaw)};
    for (double extra = 0.0; extra <= 0.6 + 1e-9; extra += 0.1) {
      for (const double side : {1.0, -1.0}) {
        const core::Vec2 spot =
            on_axis.position() + side * (params_.wait_offset_m + extra) * normal;
        if (outside_regions(spot) && !taken(request, spot) && free_way(on_axis.position(), spot)) {
          const core::Vec2 entry = plan.poses[stop.entry_index].position();
          stop.stop_pose = {spot.x, spot.y, std::atan2(entry.y - spot.y, entry.x - spot.x)};
          stop.stop_index = k;
          stop.at_wait_point = true;
          return;
        }
      }
    }
  }
}

bool GlobalPlanner::taken(const PlanRequest& request, core::Vec2 spot) {
  for (const Occupant& o : request.occupants) {
    if (core::distance(o.position, spot) < o.clearance_m) {
      return true;
    }
  }
  return false;
}

bool GlobalPlanner::reachable_beside(const PlanRequest& request, const core::Region& region,
                                     const GlobalPlan& plan, const RegionStop& stop,
                                     core::Vec2 spot) const {
  const core::Grid<std::uint8_t>& costs = *request.costs;
  const double step = 0.5 * costs.resolution_m();
  const auto free_way = [&](core::Vec2 a, core::Vec2 b) {
    const int n = std::max(1, static_cast<int>(std::ceil(core::distance(a, b) / step)));
    for (int i = 0; i <= n; ++i) {
      const core::Vec2 p = a + (static_cast<double>(i) / n) * (b - a);
      const auto c = costs.value_at(p);
      if (!c || *c >= params_.lethal_cost || *c == core::kUnknownCost ||
          region.in_inflation_region(p)) {
        return false;
      }
    }
    return true;
  };
  // From the path poses up to the stop, walking back 6 m at most (a tenth of a metre apart).
  double walked = 0.0;
  double since_check = 1.0;
  for (std::size_t k = stop.stop_index + 1; k-- > 0 && walked <= 6.0;) {
    if (k + 1 <= stop.stop_index) {
      const double d = core::distance(plan.poses[k].position(), plan.poses[k + 1].position());
      walked += d;
      since_check += d;
    }
    if (since_check >= 0.1) {
      since_check = 0.0;
      if (free_way(plan.poses[k].position(), spot)) {
        return true;
      }
    }
  }
  return false;
}

void GlobalPlanner::find_region_stops(const PlanRequest& request, GlobalPlan& out) const {
  if (params_.region_policy != RegionPolicy::stop) {
    return;
  }
  const auto& poses = out.poses;
  for (std::size_t r = 0; r < request.regions.size(); ++r) {
    const RegionView& view = request.regions[r];
    if (view.held || view.region == nullptr) {
      continue;
    }
    const core::Region& region = *view.region;
    // A plan that starts in the region's inflation region and leaves it belongs to a robot
    // on its way out (it re-planned just after its release): that stretch needs no ticket,
    // and waiting inside would block the region. Starting in the margin and heading into the
    // polygon is the way in, and keeps its stop.
    std::size_t first = 0;
    bool crosses_polygon = false;
    while (first < poses.size() && region.in_inflation_region(poses[first].position())) {
      crosses_polygon =
          crosses_polygon || region.hull.signed_distance(poses[first].position()) <= 0.0;
      ++first;
    }
    const bool starts_inside =
        !poses.empty() && region.hull.signed_distance(poses.front().position()) <= 0.0;
    if (first == poses.size() || (crosses_polygon && !starts_inside)) {
      first = 0;
    }
    std::size_t entry = poses.size();
    for (std::size_t k = first; k < poses.size(); ++k) {
      if (region.in_inflation_region(poses[k].position())) {
        entry = k;
        break;
      }
    }
    if (entry == poses.size()) {
      continue;
    }
    RegionStop stop;
    stop.region_index = r;
    stop.entry_index = entry;
    stop.exit_index = poses.size();
    for (std::size_t k = entry + 1; k < poses.size(); ++k) {
      if (!region.in_inflation_region(poses[k].position())) {
        stop.exit_index = k;
        break;
      }
    }
    const double clearance = region.margin_m + params_.region_stop_distance_m;
    stop.stop_index = 0;
    for (std::size_t k = entry; k-- > 0;) {
      if (region.hull.signed_distance(poses[k].position()) >= clearance) {
        stop.stop_index = k;
        break;
      }
    }
    stop.stop_pose = poses[stop.stop_index];
    // A configured wait point replaces the path point: the one nearest the entry, outside
    // the inflation region, facing the entry.
    // Only one the robot can reach from its side of the region: a straight traversable way
    // from the path before the stop that stays out of the region. The nearest to the entry
    // may lie in an alcove of another arm, reached only across the region.
    const core::Vec2 entry_point = poses[entry].position();
    double best = std::numeric_limits<double>::infinity();
    for (const core::Vec2& w : region.wait_points) {
      if (region.in_inflation_region(w) || taken(request, w) ||
          !reachable_beside(request, region, out, stop, w)) {
        continue;
      }
      const double d = core::distance(w, entry_point);
      if (d < best) {
        best = d;
        stop.stop_pose = {w.x, w.y, std::atan2(entry_point.y - w.y, entry_point.x - w.x)};
        stop.at_wait_point = true;
      }
    }
    if (!stop.at_wait_point && params_.wait_offset_m > 0.0) {
      side_wait_spot(request, region, out, stop);
    }
    out.region_stops.push_back(stop);
  }
  std::sort(out.region_stops.begin(), out.region_stops.end(),
            [](const RegionStop& a, const RegionStop& b) { return a.entry_index < b.entry_index; });
}

}  // namespace amr::planning
