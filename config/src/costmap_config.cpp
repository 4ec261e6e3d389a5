#include "amr/config/costmap_config.hpp"

#include <set>

#include "amr/config/yaml_reader.hpp"

namespace amr::config {

void read_section(MapReader& r, CostmapConfig& c) {
  static const std::vector<std::string> kLayerNames{
      "static", "obstacle", "inflation", "prohibition", "lane", "fleet", "region"};
  r.field("layers", c.layers, one_of(kLayerNames))
      .field("robot_radius_m", c.robot_radius_m, greater_than(0.0))
      .field("footprint_padding_m", c.footprint_padding_m, at_least(0.0))
      .field("local_width_m", c.local_width_m, greater_than(0.0))
      .field("local_height_m", c.local_height_m, greater_than(0.0))
      .field("local_resolution_m", c.local_resolution_m, greater_than(0.0))
      .field("max_compose_rate_hz", c.max_compose_rate_hz, greater_than(0.0))
      .field("tick_rate_hz", c.tick_rate_hz, greater_than(0.0))
      .field("rt_priority", c.rt_priority, in_range(0, 98))
      .field("track_unknown", c.track_unknown);
  std::set<std::string> seen;
  for (const auto& layer : c.layers) {
    if (!seen.insert(layer).second) {
      r.report("layers", "expected each layer at most once, got '" + layer + "' twice");
    }
  }
  // Inflation grows the body obstacles (static, obstacle, prohibition) wherever they are
  // listed; listed without any of them it inflates nothing, which is never what was meant.
  if (seen.count("inflation") > 0 && seen.count("static") == 0 && seen.count("obstacle") == 0 &&
      seen.count("prohibition") == 0) {
    r.report("layers",
             "expected 'static', 'obstacle' or 'prohibition' with 'inflation' (it inflates only "
             "those), got none of them");
  }

  auto obstacle = r.section("obstacle");
  obstacle.field("max_obstacle_range_m", c.obstacle.max_obstacle_range_m, greater_than(0.0))
      .field("raytrace_max_range_m", c.obstacle.raytrace_max_range_m, greater_than(0.0));
  obstacle.finish();

  auto inflation = r.section("inflation");
  inflation.field("inflation_radius_m", c.inflation.inflation_radius_m, at_least(0.0))
      .field("cost_scaling_factor", c.inflation.cost_scaling_factor, greater_than(0.0));
  inflation.finish();

  auto prohibition = r.section("prohibition");
  prohibition.field("cost", c.prohibition.cost, in_range(1, 254));
  prohibition.finish();

  auto lane = r.section("lane");
  lane.field("forward_cos", c.lane.forward_cos, in_range(-1.0, 1.0))
      .field("backward_cos", c.lane.backward_cos, in_range(-1.0, 1.0))
      .field("cost_with", c.lane.cost_with, in_range(0, 254))
      .field("cost_across", c.lane.cost_across, in_range(0, 254))
      .field("cost_against", c.lane.cost_against, in_range(0, 254))
      .field("yaw_step_rad", c.lane.yaw_step_rad, greater_than(0.0));
  if (c.lane.backward_cos >= c.lane.forward_cos) {
    lane.report("backward_cos",
                "expected a number < forward_cos (" + std::to_string(c.lane.forward_cos) + ")");
  }
  lane.finish();

  auto fleet = r.section("fleet");
  fleet.field("stale_timeout_s", c.fleet.stale_timeout_s, greater_than(0.0))
      .field("fade_s", c.fleet.fade_s, in_range(0.0, 60.0))
      .field("inflation_radius_m", c.fleet.inflation_radius_m, at_least(0.0))
      .field("cost_scaling_factor", c.fleet.cost_scaling_factor, greater_than(0.0));
  fleet.finish();
  r.finish();
}

}  // namespace amr::config
