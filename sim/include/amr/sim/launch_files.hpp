#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "amr/config/comm_config.hpp"

#include "amr/core/result.hpp"
#include "amr/sim/scenario.hpp"

namespace amr::sim {

/// [s] requests for a region this close together are decided by priority: the paper's narrow
/// path has B (the higher priority) pass first although both arrive at about the same time.
/// Every scenario run uses it, lockstep, DDS and multi-process alike.
inline constexpr double kScenarioContentionWindowS = 0.5;

/// What the processes of a multi-process run (`amr sim --world-only`) are started with.
struct LaunchOptions {
  std::filesystem::path dir;               ///< where the files go (created)
  int domain_id = 77;                      ///< DDS domain of every process
  std::map<std::string, std::string> can;  ///< robot id -> SocketCAN interface
  /// A partial robot.yaml merged over every robot's config, key by key (e.g. a slower control
  /// rate for an emulated machine); the scenario's layers, radius, interface and domain still
  /// win. Empty: none.
  std::filesystem::path robot_overlay;
  /// DDS transport profile of every process (DESIGN.md, comm.transport): "local" (default:
  /// shared memory + UDP on 127.0.0.1) or "network" (UDPv4 on the interfaces below, + shared
  /// memory between processes of one host).
  std::string transport = "local";
  /// For "network": the IPv4 addresses the robots (and the simulator) use; required.
  std::vector<std::string> interfaces{};
  /// For "network": the traffic server's addresses; empty: `interfaces` (one host). A
  /// server in a network namespace of its own (the network fault tests) has another address.
  std::vector<std::string> server_interfaces{};
};

struct RobotLaunch {
  std::string id;
  std::filesystem::path config;  ///< robot.yaml for amrd
  std::string can_interface;
  std::vector<std::string> argv;  ///< amrd's command line
};

struct Launch {
  std::filesystem::path traffic_config;  ///< traffic.yaml for amr-traffic-server
  std::vector<std::string> server_argv;
  std::vector<RobotLaunch> robots;
  std::filesystem::path commands;  ///< the command lines, one per line (commands.txt)
};

/// Writes the traffic server's and each robot's configuration for running `scenario` as
/// separate processes: traffic.yaml (the scenario's map, masks and regions; regions.yaml when
/// the scenario lists them inline), `<robot>.yaml` (the robot's config with the scenario's
/// layers and radius, its CAN interface and the domain), and commands.txt with the
/// `amr-traffic-server` and `amrd` command lines (binaries by name: on PATH). Every robot needs
/// an interface in `options.can`. Each file is read back with its real loader before this
/// returns, so a launch that would not start is an error here, naming the file.
core::Result<Launch> write_launch_files(const Scenario& scenario, const LaunchOptions& options);

/// "amr_a=vcan0,amr_b=vcan1" -> map; an empty text gives robot i the interface vcan<i>.
/// Errors name the entry and what was expected (every robot once, no unknown robot).
/// The comm section of the simulator's own participant and the robots' (`server` false) or the
/// traffic server's (`server` true) under `options`; an error when "network" has no addresses
/// or the profile is neither "local" nor "network".
core::Result<config::CommConfig> launch_comm(const LaunchOptions& options, bool server);

core::Result<std::map<std::string, std::string>> parse_can_map(const std::string& text,
                                                               const Scenario& scenario);

}  // namespace amr::sim
