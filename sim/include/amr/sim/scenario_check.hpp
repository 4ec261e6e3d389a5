#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "amr/core/grid.hpp"
#include "amr/core/result.hpp"
#include "amr/sim/scenario.hpp"

namespace amr::sim {

struct ScenarioCheckOptions {
  /// [m] a start or goal keeps this gap between the robot's circle and any wall or keep-out
  /// cell (beyond its radius).
  double clearance_margin_m = 0.2;
};

/// How much the robots' routes use one exclusive region: robots pass it one at a time, so a
/// busy region, not the longest route, can set how long a scenario takes.
struct RegionLoad {
  std::string region_id;
  int passes = 0;         ///< route legs that enter its inflation region (polygon + margin)
  double length_m = 0.0;  ///< [m] route length inside it, over every robot
};

/// [s] the region's passes end to end: its route length at 0.5 m/s plus 5 s per pass to hand
/// it over (release, grant, start from the wait point). What the generator's time limit
/// allows for the busiest region.
double region_turns_s(const RegionLoad& load);

/// What validate_scenario found, per robot.
struct ScenarioCheck {
  std::vector<std::string> problems;  ///< "robots[1] (amr_b): plan[2] goto (3, 4): ..."
  /// [m] per robot: the length of its A* route through its goals (0 when a goal failed).
  std::vector<double> route_length_m;
  /// Per region of the scenario, in its order; counts the routes of reached goals.
  std::vector<RegionLoad> region_load;
};

/// Checks a scenario as the generator promises it (and as a user's own file should be):
/// starts and goals lie on free cells of the robots' map with radius + clearance margin to any
/// wall and keep-out cell; starts lie outside every region's inflation region and goals outside
/// every region polygon; starts are apart from each other, and so are final goals; every goal
/// is reachable from the step before under the lane rules, by the planning module's A* on the
/// static map + keep-out + lanes dilated by the robot's footprint (radius + its config's
/// footprint padding), with no robots in the way. Problems name the robot, step and place.
/// Errors: the map or a mask that does not load.
core::Result<ScenarioCheck> check_scenario(const Scenario& scenario,
                                           const ScenarioCheckOptions& options = {});

/// Cells the footprint cannot be on: every cell whose centre lies within `radius_m` of a
/// lethal or unknown cell of `map` or a lethal cell of `keep_out` (nullable) gets 254, the
/// rest 0. What the global planner is asked to route on when judging reachability.
core::Grid<std::uint8_t> footprint_blocked(const core::Grid<std::uint8_t>& map,
                                           const core::Grid<std::uint8_t>* keep_out,
                                           double radius_m);

/// check_scenario, turned into an error listing every problem (invalid_argument) or ok.
core::Status validate_scenario(const Scenario& scenario, const ScenarioCheckOptions& options = {});

}  // namespace amr::sim
