#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "amr/core/pose.hpp"
#include "amr/core/region.hpp"

namespace amr::sim {

/// One step of a robot's plan, executed in order.
struct PlanStep {
  enum class Kind { go_to, dwell };
  Kind kind = Kind::go_to;
  core::Pose2 goal{};    ///< for go_to [m, m, rad]
  double dwell_s = 0.0;  ///< for dwell [s]
};

struct ScenarioRobot {
  std::string id;
  core::Pose2 start{};
  int priority = 0;  ///< larger wins a contested region
  double radius_m = 0.3;
  std::filesystem::path config;  ///< robot.yaml; empty = built-in defaults
  std::vector<PlanStep> plan;
};

/// A scenario file (DESIGN.md, "Scenario file"). Paths are resolved against the file's folder.
struct Scenario {
  std::string name;
  std::filesystem::path file;   ///< the scenario file itself
  std::filesystem::path world;  ///< map_server YAML the lidar sees
  std::filesystem::path map;    ///< static map given to robots (default: world)
  std::optional<std::filesystem::path> prohibition_mask;
  std::optional<std::filesystem::path> lane_mask;
  std::vector<core::Region> regions;
  std::vector<std::string> layers;  ///< costmap layers enabled on the robots
  std::vector<ScenarioRobot> robots;
  double time_limit_s = 180.0;
};

/// Loads and validates a scenario. Throws config::ConfigError listing every problem (file,
/// key path, expected, got): unknown keys, missing robots, duplicate robot ids, bad poses,
/// unknown layers, regions that are not convex areas, referenced files that do not exist.
Scenario load_scenario(const std::filesystem::path& file);

}  // namespace amr::sim
