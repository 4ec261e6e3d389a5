#include "amr/sim/world.hpp"

namespace amr::sim {

core::Result<World> load_world(const Scenario& scenario) {
  World w;
  auto world = costmap::load_map(scenario.world);
  if (!world) {
    return world.error();
  }
  w.world = std::move(*world);
  if (scenario.prohibition_mask) {
    auto mask = costmap::load_map(*scenario.prohibition_mask);
    if (!mask) {
      return mask.error();
    }
    w.prohibition = std::move(mask->costs);
  }
  if (scenario.lane_mask) {
    auto lanes = costmap::load_lane_mask(*scenario.lane_mask);
    if (!lanes) {
      return lanes.error();
    }
    w.lanes = std::move(*lanes);
  }
  w.regions = scenario.regions;
  return w;
}

MetricsRecorder::Inputs metrics_inputs(const std::string& scenario_name, const World& world) {
  MetricsRecorder::Inputs in;
  in.scenario = scenario_name;
  in.world = &world.world.costs;
  in.prohibition = world.prohibition ? &*world.prohibition : nullptr;
  in.lanes = world.lanes ? &*world.lanes : nullptr;
  in.regions = world.regions;
  return in;
}

}  // namespace amr::sim
