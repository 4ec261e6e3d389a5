#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "tune_grid.hpp"

namespace amr::tools::tune {

/// What one parameter set did in its simulator run, reduced to what the table ranks by.
struct SetResult {
  std::size_t index = 0;  ///< position in the grid
  std::string label;
  std::filesystem::path dir;  ///< the run's output (metrics.json, final.png, dwa.yaml)
  bool ran = false;           ///< the simulator exited 0 and wrote metrics.json
  std::string error;          ///< why not, when !ran
  /// Robots that did not finish their plan + collisions + robots that spent time on prohibited
  /// cells or against a lane. A run that failed counts one more than its robots.
  int failures = 0;
  double time_to_goal_s = 0.0;  ///< the last robot's finish time (sim time when unfinished)
  double path_length_m = 0.0;   ///< summed over the robots
  double min_clearance_m = 0.0;
  double min_separation_m = 0.0;
  bool multi_robot = false;
  double wall_s = 0.0;
};

/// Reads DIR/metrics.json into `r` (ran, failures, times, lengths, clearances); false with
/// r.error set when the file is missing or does not follow the contract.
bool read_metrics(const std::filesystem::path& file, SetResult& r);

/// Best first: fewer failures, then an earlier finish, a shorter path, more clearance; the
/// grid order breaks remaining ties.
void rank(std::vector<SetResult>& results);

/// The table amr tune prints (one row per set, best first).
std::string table(const std::vector<SetResult>& ranked);

/// The same as a JSON array (field names as SetResult's).
std::string to_json(const std::vector<SetResult>& ranked);

}  // namespace amr::tools::tune
