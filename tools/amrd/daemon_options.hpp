#pragma once

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "amr/config/robot_config.hpp"
#include "amr/core/pose.hpp"

namespace amr::tools {

/// Where amrd's lidar scans come from.
enum class LidarSource {
  topic,  ///< `/<robot>/scan` over DDS (a lidar driver, `amr sim --world-only`, a test)
  none,   ///< no lidar: odometry only, AMCL and the obstacle layers get nothing
};

/// amrd's command line, checked, with robot.yaml loaded and the overrides applied.
struct DaemonOptions {
  std::filesystem::path config_file;
  config::RobotConfig config;
  std::string robot_id;
  std::string can = "can0";  ///< SocketCAN interface, or "virtual" (emulated modules)
  LidarSource lidar = LidarSource::topic;
  core::Pose2 initial_pose{};  ///< [m, m, rad] map frame
  int priority = 0;            ///< larger wins a contested region
  double map_timeout_s = 30.0;
  /// A DWA parameter file kept live (re-read when it changes or on SIGHUP); without it the
  /// dwa: section of robot.yaml applies and stays.
  std::optional<std::filesystem::path> dwa_file;
  /// Diagnostics: map points whose local costmap cost is logged on every change
  /// (CostmapProbe; `amr latency --robot amrd` reads the lines). Empty: no probe thread.
  std::vector<core::Vec2> costmap_probe;
};

inline constexpr const char* kDaemonUsage =
    "usage: amrd --config robot.yaml --robot ID [--can IF|virtual] [--lidar topic|none]\n"
    "            [--domain N] [--profile local|network] [--pose X,Y,YAW] [--priority P]\n"
    "            [--rt-priority P] [--no-mlock] [--map-timeout-s S] [--dwa dwa.yaml]\n"
    "            [--costmap-probe \"X,Y;X,Y;...\"]\n"
    "  Runs one robot: control loop on the wheel modules, AMCL, layered costmaps, region\n"
    "  tickets, A* and DWA, over Fast DDS with the traffic server (/map, masks, /regions,\n"
    "  /multi_robot, /ticket_reply in; /ID/pose, /ticket out) and operators (/ID/goal in,\n"
    "  /ID/status out; `amr ctl goto`, `amr ctl robots`).\n"
    "  --can IF       SocketCAN interface (default: can.interface of robot.yaml); `virtual`\n"
    "                 emulates both wheel modules in-process on a VirtualCanBus (tests, demos)\n"
    "  --lidar topic  scans from the DDS topic /ID/scan (default); none: odometry only\n"
    "  --domain N, --profile local|network   override comm.domain_id / comm.transport\n"
    "  --pose X,Y,YAW initial pose in the map frame [m, m, rad] (default 0,0,0)\n"
    "  --rt-priority P, --no-mlock          override control.rt_priority / lock_memory\n"
    "  --dwa FILE     DWA parameters from FILE (config/dwa.yaml keys), re-read when it changes\n"
    "                 or on SIGHUP; an invalid edit is logged and the running set stays\n"
    "  --costmap-probe POINTS  diagnostics: log the local costmap's cost at these map points\n"
    "                 [m] (up to 16, ';'-separated) with the wall-clock time of each new\n"
    "                 snapshot that changes one of them (used by `amr latency --robot amrd`)\n"
    "  SIGINT / SIGTERM: wheels stopped (zero velocity, drives disabled), held region tickets\n"
    "  released, exit 0. Exit 1 when start-up fails (config, CAN, DDS, no /map), 2 on usage.\n";

/// Throws UsageError for a bad command line and config::ConfigError for a bad robot.yaml.
DaemonOptions parse_daemon_options(std::span<const std::string> argv);

}  // namespace amr::tools
