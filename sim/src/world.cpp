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

}  // namespace amr::sim
