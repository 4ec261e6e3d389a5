#include "amr/costmap/costmap_builder.hpp"

#include <cmath>

namespace amr::costmap {

core::LaneRule lane_rule_of(const config::CostmapConfig& c) noexcept {
  core::LaneRule rule;
  rule.forward_cos = c.lane.forward_cos;
  rule.backward_cos = c.lane.backward_cos;
  rule.cost_with = static_cast<std::uint8_t>(c.lane.cost_with);
  rule.cost_across = static_cast<std::uint8_t>(c.lane.cost_across);
  rule.cost_against = static_cast<std::uint8_t>(c.lane.cost_against);
  return rule;
}

BuiltCostmap build_costmap(const config::CostmapConfig& c, const core::GridGeometry& geometry,
                           bool rolling, const std::string& robot_id) {
  CostmapOptions options;
  options.rolling = rolling;
  options.robot_id = robot_id;
  options.geometry = geometry;
  if (rolling) {
    options.geometry.resolution_m = c.local_resolution_m;
    options.geometry.width =
        std::max(1, static_cast<int>(std::lround(c.local_width_m / c.local_resolution_m)));
    options.geometry.height =
        std::max(1, static_cast<int>(std::lround(c.local_height_m / c.local_resolution_m)));
  }
  BuiltCostmap built{std::make_unique<LayeredCostmap>(options), {}};
  LayeredCostmap& m = *built.costmap;
  LayerHandles& h = built.layers;
  for (const std::string& name : c.layers) {
    if (name == "static") {
      h.static_layer = &m.add_layer<StaticLayer>(c.track_unknown);
    } else if (name == "obstacle") {
      h.obstacle = &m.add_layer<ObstacleLayer>(c.obstacle.max_obstacle_range_m,
                                               c.obstacle.raytrace_max_range_m);
    } else if (name == "inflation") {
      h.inflation = &m.add_layer<InflationLayer>(c.inflation.inflation_radius_m,
                                                 c.inflation.cost_scaling_factor, c.robot_radius_m);
    } else if (name == "prohibition") {
      h.prohibition = &m.add_layer<ProhibitionLayer>(static_cast<std::uint8_t>(c.prohibition.cost));
      h.prohibition->set_reference_geometry(geometry);
    } else if (name == "lane") {
      h.lane = &m.add_layer<LaneLayer>(lane_rule_of(c), c.lane.yaw_step_rad);
      h.lane->set_reference_geometry(geometry);
    } else if (name == "fleet") {
      h.fleet = &m.add_layer<FleetLayer>(c.fleet.inflation_radius_m, c.fleet.cost_scaling_factor,
                                         c.fleet.stale_timeout_s, c.fleet.fade_s);
    } else if (name == "region") {
      h.region = &m.add_layer<RegionLayer>();
    }
  }
  return built;
}

}  // namespace amr::costmap
