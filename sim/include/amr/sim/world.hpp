#pragma once

#include <optional>
#include <vector>

#include "amr/core/grid.hpp"
#include "amr/core/region.hpp"
#include "amr/costmap/map_io.hpp"
#include "amr/sim/metrics.hpp"
#include "amr/sim/scenario.hpp"

namespace amr::sim {

/// What is really there: the world map the lidar sees, and the masks the metrics judge by.
struct World {
  costmap::LoadedMap world;
  std::optional<core::Grid<std::uint8_t>> prohibition;  ///< prohibition mask costs (254 = no)
  std::optional<core::Grid<std::uint16_t>> lanes;
  std::vector<core::Region> regions;
};

/// Loads the scenario's world, prohibition and lane masks. Errors name the file.
core::Result<World> load_world(const Scenario& scenario);

/// What the metrics judge a run of `scenario_name` in `world` by (borrows from `world`).
MetricsRecorder::Inputs metrics_inputs(const std::string& scenario_name, const World& world);

}  // namespace amr::sim
