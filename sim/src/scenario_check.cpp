#include "amr/sim/scenario_check.hpp"

#include <cmath>
#include <sstream>

#include "amr/config/robot_config.hpp"
#include "amr/core/cost_values.hpp"
#include "amr/costmap/costmap_builder.hpp"
#include "amr/costmap/map_io.hpp"
#include "amr/planning/global_planner.hpp"
#include "amr/sim/metrics.hpp"

namespace amr::sim {

namespace {

std::string at(core::Vec2 p) {
  std::ostringstream o;
  o.precision(3);
  o << "(" << p.x << ", " << p.y << ")";
  return o.str();
}

double route_length(const planning::GlobalPlan& plan) {
  double l = 0.0;
  for (std::size_t i = 1; i < plan.poses.size(); ++i) {
    l += core::distance(plan.poses[i - 1].position(), plan.poses[i].position());
  }
  return l;
}

void add_region_load(const planning::GlobalPlan& plan, const core::Region& region,
                     RegionLoad& load) {
  bool was_inside = false;
  for (std::size_t i = 0; i < plan.poses.size(); ++i) {
    const bool inside = region.in_inflation_region(plan.poses[i].position());
    if (inside && !was_inside) {
      ++load.passes;
    }
    if (inside && was_inside) {
      load.length_m += core::distance(plan.poses[i - 1].position(), plan.poses[i].position());
    }
    was_inside = inside;
  }
}

}  // namespace

double region_turns_s(const RegionLoad& load) {
  return load.length_m / 0.5 + 5.0 * static_cast<double>(load.passes);
}

// Only cells on the boundary of a blocked area can be nearest to a free cell, so only they
// stamp their disc.
core::Grid<std::uint8_t> footprint_blocked(const core::Grid<std::uint8_t>& map,
                                           const core::Grid<std::uint8_t>* keep_out,
                                           double radius_m) {
  const auto& g = map.geometry();
  const auto blocked = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= g.width || y >= g.height) {
      return true;
    }
    const std::uint8_t c = map.at({x, y});
    if (c >= core::kLethalCost) {
      return true;
    }
    return keep_out != nullptr && keep_out->at({x, y}) >= core::kLethalCost;
  };
  core::Grid<std::uint8_t> out(g, core::kFreeCost);
  const int r = static_cast<int>(std::ceil(radius_m / g.resolution_m));
  const double r2 = std::pow(radius_m / g.resolution_m, 2);
  for (int y = 0; y < g.height; ++y) {
    for (int x = 0; x < g.width; ++x) {
      if (!blocked(x, y)) {
        continue;
      }
      out.at({x, y}) = core::kLethalCost;
      if (blocked(x - 1, y) && blocked(x + 1, y) && blocked(x, y - 1) && blocked(x, y + 1)) {
        continue;
      }
      for (int dy = -r; dy <= r; ++dy) {
        for (int dx = -r; dx <= r; ++dx) {
          const core::Cell c{x + dx, y + dy};
          if (g.in_bounds(c) && dx * dx + dy * dy <= r2) {
            out.at(c) = core::kLethalCost;
          }
        }
      }
    }
  }
  return out;
}

core::Result<ScenarioCheck> check_scenario(const Scenario& s, const ScenarioCheckOptions& options) {
  auto map = costmap::load_map(s.map);
  if (!map) {
    return map.error();
  }
  std::optional<costmap::LoadedMap> keep_out;
  if (s.prohibition_mask) {
    auto k = costmap::load_map(*s.prohibition_mask);
    if (!k) {
      return k.error();
    }
    if (!k->costs.geometry().same_as(map->costs.geometry())) {
      return core::make_error(
          core::ErrorCode::invalid_argument,
          s.prohibition_mask->string() + ": expected the geometry of the map " + s.map.string());
    }
    keep_out = std::move(*k);
  }
  std::optional<core::Grid<std::uint16_t>> lanes;
  if (s.lane_mask) {
    auto l = costmap::load_lane_mask(*s.lane_mask);
    if (!l) {
      return l.error();
    }
    if (!l->geometry().same_as(map->costs.geometry())) {
      return core::make_error(
          core::ErrorCode::invalid_argument,
          s.lane_mask->string() + ": expected the geometry of the map " + s.map.string());
    }
    lanes = std::move(*l);
  }
  const core::Grid<std::uint8_t>* keep = keep_out ? &keep_out->costs : nullptr;

  ScenarioCheck check;
  for (const auto& reg : s.regions) {
    check.region_load.push_back({reg.id, 0, 0.0});
  }
  std::map<double, core::Grid<std::uint8_t>> blocked_by_footprint;
  const auto clear_of = [&](const ScenarioRobot& r, core::Vec2 p) -> std::string {
    const double need = options.clearance_margin_m;
    if (!map->costs.geometry().world_to_cell(p)) {
      return "outside the map";
    }
    if (MetricsRecorder::world_gap_m(map->costs, p, r.radius_m, need) < need ||
        map->costs.value_at(p).value_or(core::kUnknownCost) != core::kFreeCost) {
      return "not in free space with " + std::to_string(r.radius_m + need).substr(0, 4) +
             " m clearance to the walls";
    }
    if (keep != nullptr && (MetricsRecorder::world_gap_m(*keep, p, r.radius_m, need) < need)) {
      return "within " + std::to_string(r.radius_m + need).substr(0, 4) + " m of a keep-out cell";
    }
    return {};
  };

  std::vector<core::Vec2> starts;
  std::vector<core::Vec2> finals;
  for (std::size_t i = 0; i < s.robots.size(); ++i) {
    const ScenarioRobot& r = s.robots[i];
    const std::string who = "robots[" + std::to_string(i) + "] (" + r.id + "): ";
    const auto problem = [&](const std::string& m) { check.problems.push_back(who + m); };
    config::RobotConfig cfg;
    if (!r.config.empty()) {
      auto loaded = config::try_load_robot_config(r.config);
      if (!loaded) {
        return core::make_error(loaded.error().code, who + loaded.error().message);
      }
      cfg = std::move(*loaded);
    }
    const double footprint = r.radius_m + cfg.costmap.footprint_padding_m;
    auto it = blocked_by_footprint.find(footprint);
    if (it == blocked_by_footprint.end()) {
      it = blocked_by_footprint.emplace(footprint, footprint_blocked(map->costs, keep, footprint))
               .first;
    }
    planning::GlobalPlannerParams params = planning::GlobalPlannerParams::from_config(
        cfg.planning, costmap::lane_rule_of(cfg.costmap));
    params.lane_aware = true;
    params.allow_unknown = false;
    params.goal_tolerance_m = 0.0;
    params.lethal_cost = core::kLethalCost;
    planning::GlobalPlanner planner(params);

    const core::Vec2 start = r.start.position();
    if (const auto why = clear_of(r, start); !why.empty()) {
      problem("start " + at(start) + ": " + why);
    }
    for (const auto& reg : s.regions) {
      if (reg.in_inflation_region(start)) {
        problem("start " + at(start) + ": inside region " + reg.id + " (or its margin)");
      }
    }
    for (std::size_t j = 0; j < starts.size(); ++j) {
      if (core::distance(starts[j], start) <
          s.robots[j].radius_m + r.radius_m + options.clearance_margin_m) {
        problem("start " + at(start) + ": too close to the start of " + s.robots[j].id);
      }
    }
    starts.push_back(start);

    double length = 0.0;
    bool all_reached = true;
    core::Pose2 from = r.start;
    std::optional<core::Vec2> last_goal;
    for (std::size_t k = 0; k < r.plan.size(); ++k) {
      const PlanStep& step = r.plan[k];
      if (step.kind != PlanStep::Kind::go_to) {
        continue;
      }
      const core::Vec2 g = step.goal.position();
      const std::string where = "plan[" + std::to_string(k) + "] goto " + at(g) + ": ";
      if (const auto why = clear_of(r, g); !why.empty()) {
        problem(where + why);
        all_reached = false;
        continue;
      }
      for (const auto& reg : s.regions) {
        if (reg.contains(g)) {
          problem(where + "inside region " + reg.id + " (a robot parked there holds it)");
        }
      }
      planning::GlobalPlan plan;
      const planning::PlanRequest req{from, step.goal, &it->second, lanes ? &*lanes : nullptr, {}};
      const auto status = planner.plan(req, plan);
      if (status != planning::PlanStatus::ok) {
        problem(where + "not reachable from " + at(from.position()) + " (" +
                std::string(planning::to_string(status)) +
                " on the static map + keep-out + lanes, footprint " +
                std::to_string(footprint).substr(0, 4) + " m)");
        all_reached = false;
      } else {
        length += route_length(plan);
        for (std::size_t n = 0; n < s.regions.size(); ++n) {
          add_region_load(plan, s.regions[n], check.region_load[n]);
        }
      }
      from = step.goal;
      last_goal = g;
    }
    if (last_goal) {
      for (std::size_t j = 0; j < finals.size(); ++j) {
        if (core::distance(finals[j], *last_goal) < 2.0 * r.radius_m + options.clearance_margin_m) {
          problem("final goal " + at(*last_goal) + ": too close to another robot's final goal");
        }
      }
      finals.push_back(*last_goal);
    }
    check.route_length_m.push_back(all_reached ? length : 0.0);
  }
  return check;
}

core::Status validate_scenario(const Scenario& scenario, const ScenarioCheckOptions& options) {
  auto check = check_scenario(scenario, options);
  if (!check) {
    return check.error();
  }
  if (check->problems.empty()) {
    return {};
  }
  std::string message = scenario.file.string() + ": the scenario does not hold up:";
  for (const auto& p : check->problems) {
    message += "\n  " + p;
  }
  return core::make_error(core::ErrorCode::invalid_argument, message);
}

}  // namespace amr::sim
