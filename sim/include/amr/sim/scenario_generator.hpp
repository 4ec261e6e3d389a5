#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "amr/core/result.hpp"
#include "amr/sim/scenario.hpp"
#include "amr/sim/warehouse_layout.hpp"

namespace amr::sim {

/// `amr scenario generate` (docs/fleet-suite.md).
struct GeneratorOptions {
  LayoutKind layout = LayoutKind::aisles;
  LayoutFeatures features;
  /// A traffic server config (config/traffic.yaml format): its map, masks and regions are kept
  /// as they are and only robots and missions are generated; `layout` and `features` unused.
  std::optional<std::filesystem::path> site;
  int robots = 2;
  std::uint64_t seed = 1;
  std::string name;                    ///< empty: "<layout>_<N>r_s<seed>"
  std::filesystem::path out_dir;       ///< scenario.yaml, maps, masks, regions.yaml, robot.yaml
  std::filesystem::path robot_config;  ///< robot.yaml copied next to the scenario (required)
  double robot_radius_m = 0.3;
};

/// What was written, for the caller's report.
struct GeneratedScenario {
  std::filesystem::path file;  ///< out_dir/scenario.yaml
  Scenario scenario;           ///< as load_scenario reads the file back
};

/// Draws the layout (or loads the site), places the robots and their plans by seed, writes
/// the scenario with its files and validates what it wrote (validate_scenario); the same
/// options give the same bytes. Errors name the option or file at fault.
core::Result<GeneratedScenario> generate_scenario(const GeneratorOptions& options);

/// Writes a copy of a scenario file that keeps only the robot `robot_id` (same world, masks
/// and regions): that robot's time alone, against which the fleet suite scores its time in
/// the fleet. Returns the file written (`out_file`).
core::Status write_single_robot_scenario(const std::filesystem::path& scenario_file,
                                         const std::string& robot_id,
                                         const std::filesystem::path& out_file);

/// The default scenario name: "<layout>_<N>r_s<seed>".
std::string default_scenario_name(const GeneratorOptions& options);

}  // namespace amr::sim
