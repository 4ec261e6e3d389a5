#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "amr/core/result.hpp"
#include "amr/sim/launch_files.hpp"
#include "amr/sim/metrics.hpp"
#include "amr/sim/scenario.hpp"
#include "amr/sim/world.hpp"

namespace amr::sim {

struct WorldOnlyOptions {
  std::filesystem::path out_dir;  ///< metrics.json, final.png, run.avi, launch/
  int domain_id = 77;
  std::map<std::string, std::string> can;  ///< robot id -> SocketCAN interface
  std::filesystem::path robot_overlay;     ///< LaunchOptions::robot_overlay
  double ready_timeout_s = 120.0;          ///< for every robot to boot, localize and take goals
  /// DDS profile of the simulator's participant and of the launch files (LaunchOptions):
  /// "local" (default) or "network" with the robots' and the server's IPv4 addresses.
  std::string transport = "local";
  std::vector<std::string> interfaces;         ///< LaunchOptions::interfaces
  std::vector<std::string> server_interfaces;  ///< LaunchOptions::server_interfaces
  /// When set: every true pose of the run, one line per robot and 10 ms step,
  /// "<steady_ns> <robot> <x> <y> <yaw> <v>" ([ns] of std::chrono::steady_clock, i.e.
  /// CLOCK_MONOTONIC, which other processes of the machine share; [m], [rad], [m/s]), flushed
  /// every 0.5 s. Tests check against it what happened while they disturbed the run.
  std::filesystem::path truth_trace;
  bool pictures = true;
  bool video = true;
  /// The launch files are written; start the server and the robots now (the caller prints
  /// the commands).
  std::function<void(const Launch&)> on_launch;
  /// metrics.json and the pictures are written.
  std::function<void(const Metrics&)> on_finished;
  /// After on_finished: keep the wheel modules, bodies and lidar running until `stop`, so the
  /// robots can be stopped cleanly first (without it, the run ends by cutting their hardware).
  bool hold = false;
  std::function<void(const std::string& line)> progress;
  const std::atomic<bool>* stop = nullptr;  ///< SIGINT: end the run early, write what there is
};

/// The world of a scenario without its robots' software, for a multi-process run: the robots
/// are `amrd` processes and the traffic server an `amr-traffic-server` process, all on real
/// Fast DDS, started by the caller from the files this writes (write_launch_files, in
/// `out_dir/launch`). The simulator is each robot's hardware and surroundings: its wheel
/// modules (emulated on the robot's SocketCAN interface, booted by amrd's real driver), a disc
/// body moving with them at 1 kHz, and its lidar (ray cast against the world and the other
/// robots, 10 Hz, published on `/<robot>/scan`). It plays each robot's plan as goals on
/// `/<robot>/goal` (GoalSequencer), scores the run as the lockstep simulator does (AMCL on
/// `/<robot>/pose` against where the body was at the pose's stamp) and ends when every plan
/// is finished or at the time limit. Real time only: the robots run on their own clocks.
core::Result<Metrics> run_world_only(const Scenario& scenario, const World& world,
                                     const WorldOnlyOptions& options);

}  // namespace amr::sim
