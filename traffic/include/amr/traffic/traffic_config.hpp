#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "amr/config/comm_config.hpp"
#include "amr/traffic/region_arbiter.hpp"

namespace amr::traffic {

/// `config/traffic.yaml`: what the traffic server publishes and how. Paths in the file are
/// relative to the file; the loader makes them absolute. An empty path = not published.
struct TrafficConfig {
  config::CommConfig comm;
  std::filesystem::path map;               ///< map_server YAML of the static map
  std::filesystem::path prohibition_mask;  ///< map_server YAML (8-bit image)
  std::filesystem::path lane_mask;         ///< YAML naming a 16-bit PNG
  std::filesystem::path regions;           ///< region list YAML
  double robot_radius_m = 0.3;             ///< [m] default region margin = radius + 0.2
  std::vector<std::string> robots;         ///< pose topics watched from the start
  ArbiterConfig arbiter;
  std::filesystem::path journal;         ///< arbiter journal file; empty = no persistence
  double relay_rate_hz = 10.0;           ///< [Hz] /multi_robot publication rate
  std::filesystem::path control_socket;  ///< Unix socket for `amr ctl`
};

/// Loads and validates a traffic server config; throws config::ConfigError listing every
/// problem (file, key path, expected, got).
TrafficConfig load_traffic_config(const std::filesystem::path& path);

/// Default control socket: $XDG_RUNTIME_DIR/amr-traffic-server.sock or /tmp/....
std::filesystem::path default_control_socket();

}  // namespace amr::traffic
