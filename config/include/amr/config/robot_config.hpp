#pragma once

#include <filesystem>
#include <string>

#include "amr/config/amcl_config.hpp"
#include "amr/config/can_config.hpp"
#include "amr/config/comm_config.hpp"
#include "amr/config/control_config.hpp"
#include "amr/config/costmap_config.hpp"
#include "amr/config/dwa_config.hpp"
#include "amr/config/planner_config.hpp"
#include "amr/config/wheels_config.hpp"
#include "amr/core/result.hpp"

namespace amr::config {

/// Everything one robot reads at start-up (config/robot.yaml). Parsed once, validated, then
/// passed by value to the modules.
struct RobotConfig {
  CanConfig can;
  WheelsConfig wheels;
  ControlConfig control;
  AmclConfig amcl;
  CostmapConfig costmap;
  DwaConfig dwa;
  PlannerConfig planning;  ///< robot.yaml `planning:` (global planner, regions, recovery)
  CommConfig comm;
  bool operator==(const RobotConfig&) const = default;
};

/// Loads and validates a robot file. Throws ConfigError listing every problem found.
RobotConfig load_robot_config(const std::filesystem::path& path);

/// The same, for reload paths: a bad file is an Error and the caller keeps its running values.
core::Result<RobotConfig> try_load_robot_config(const std::filesystem::path& path);

}  // namespace amr::config
