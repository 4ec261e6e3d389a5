#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "amr/core/result.hpp"
#include "amr/sim/metrics.hpp"
#include "amr/sim/warehouse_layout.hpp"

namespace amr::sim {

/// One scenario of the fleet suite: what `amr scenario generate` is asked for.
struct SuiteEntry {
  std::string name;  ///< unique; default "<layout>_<N>r_s<seed>" plus feature suffixes
  LayoutKind layout = LayoutKind::aisles;
  int robots = 2;
  std::uint64_t seed = 1;
  LayoutFeatures features;
};

/// Reads a suite list (config/suite/fleet_suite.yaml):
///   scenarios:
///     - {layout: corridor, robots: 3, seed: 4, wait_points: false, name: optional}
/// Feature keys: lanes, keep_out, regions, wait_points (booleans; absent = layout default).
/// Throws config::ConfigError listing every problem (unknown layout or key, robots outside
/// 1..64, duplicate names).
std::vector<SuiteEntry> load_suite_list(const std::filesystem::path& file);

/// One scenario's line of suite.json (DESIGN.md "Fleet suite"), plus the places where robots
/// waited longest and the stuck episodes.
struct SuiteResult {
  SuiteEntry entry;
  bool ran = false;  ///< false: `error` says why there are no figures
  std::string error;
  bool completed = false;
  int collisions = 0;
  int region_violations = 0;
  bool deadlock = false;
  int abandoned = 0;
  int stuck_episodes = 0;
  int stuck_unrecovered = 0;  ///< episodes still going when the run ended
  double loc_rmse_mean_m = 0.0;
  double loc_rmse_max_m = 0.0;
  double lane_violation_s = 0.0;  ///< summed over robots (direction of motion)
  /// Mean over robots of (time to its goals in the fleet) / (time alone in the same world);
  /// a robot that did not finish in the fleet counts with the run's end time (a lower bound),
  /// one that did not finish alone is left out. nullopt when no robot finished alone.
  std::optional<double> time_ratio_mean;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  std::vector<WaitPlace> waits;     ///< longest first (at most 3)
  std::vector<StuckEpisode> stuck;  ///< in order of their start
};

/// Scores a fleet run against the robots' single-robot times [s] (robot id -> time alone).
SuiteResult score_run(const SuiteEntry& entry, const Metrics& fleet,
                      const std::map<std::string, double>& alone_time_s);

/// suite.json text (DESIGN.md field names first; extras after them), pretty-printed.
std::string suite_json(const std::vector<SuiteResult>& results);

/// The table `amr suite` prints: one line per scenario, a summary line, then where robots
/// waited longest or got stuck.
std::string suite_table(const std::vector<SuiteResult>& results);

/// Parses metrics.json as to_json() writes it (the fields the suite needs). Errors name the
/// field that is missing or of the wrong type.
core::Result<Metrics> metrics_from_json(const std::string& text);

/// A mosaic of the scenarios' final frames: tiles of `final_png` files, each labelled with
/// its name, green when completed, red when not; a missing picture is a grey tile.
struct MosaicTile {
  std::string label;
  std::filesystem::path final_png;
  bool ok = false;
};
core::Status write_mosaic(const std::vector<MosaicTile>& tiles, const std::filesystem::path& out);

}  // namespace amr::sim
