#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "amr/config/comm_config.hpp"
#include "amr/traffic/region_arbiter.hpp"

namespace amr::traffic {

/// [s] default arbiter.restart_grace_s of the server: robots rediscover a restarted server and
/// send their poses (10 Hz and more) within about a second on one site network.
inline constexpr double kDefaultRestartGraceS = 3.0;

/// `dashboard:` of traffic.yaml: the site's browser dashboard (`amr dashboard`,
/// docs/dashboard.md), a reader of the server's topics on the same domain.
struct DashboardConfig {
  /// HOST:PORT to serve on; keep it 127.0.0.1 unless the site network is trusted (the page
  /// shows the whole fleet; actions need the token).
  std::string address = "127.0.0.1:8080";
  double rate_hz = 10.0;  ///< [Hz] live updates pushed to each browser, at most
  /// Release a region held by a lost robot, send a goal by clicking. Off by default.
  bool operator_actions = false;
  /// The secret a browser must send (Authorization: Bearer) for an action; at least 16
  /// characters when operator_actions is on. Prefer token_file.
  std::string token;
  std::filesystem::path token_file;  ///< a file holding the token (first line), else `token`
};

/// `config/traffic.yaml`: what the traffic server publishes and how. Paths in the file are
/// relative to the file; the loader makes them absolute. An empty path = not published.
struct TrafficConfig {
  config::CommConfig comm = config::server_comm_defaults();
  std::filesystem::path map;               ///< map_server YAML of the static map
  std::filesystem::path prohibition_mask;  ///< map_server YAML (8-bit image)
  std::filesystem::path lane_mask;         ///< YAML naming a 16-bit PNG
  std::filesystem::path regions;           ///< region list YAML
  double robot_radius_m = 0.3;             ///< [m] default region margin = radius + 0.2
  std::vector<std::string> robots;         ///< pose topics watched from the start
  /// The server starts with a restart grace (ArbiterConfig::restart_grace_s): whether it was
  /// restarted or not, it cannot tell without a journal, and a wrong guess double-grants.
  ArbiterConfig arbiter{.restart_grace_s = kDefaultRestartGraceS};
  std::filesystem::path journal;  ///< arbiter journal file; empty = no persistence
  /// [Hz] /multi_robot heartbeat: the whole fleet is republished at least this often (lost
  /// robots shown, a lost sample replaced) even when no new pose arrived.
  double relay_rate_hz = 10.0;
  /// Each new pose is relayed to /multi_robot as soon as it arrives (false: only the
  /// heartbeat relays, the lockstep simulator's fixed-rate behaviour).
  bool relay_on_pose = true;
  /// [Hz] cap on the event-driven relay for big fleets (n robots at r Hz would publish n * r
  /// fleet messages per second); poses arriving faster are coalesced into the next allowed
  /// publication. 0 = no cap: every new pose is relayed at once.
  double relay_max_rate_hz = 0.0;
  /// [m] > 0: each watched robot gets `/<robot>/fleet` with only the robots within this
  /// distance of it (itself included), event-driven as above, and `/multi_robot` (the whole
  /// fleet) goes out on the heartbeat only: what a robot receives grows with its neighbours,
  /// not with the site (docs/scale.md). 0 = off: robots read the whole fleet on /multi_robot.
  double relay_radius_m = 0.0;
  /// [Hz] cap on /region_state: every grant, release and queue change republishes every
  /// region's state to every robot (N robots' tickets times N regions' entries); changes
  /// closer together than the cap's period go out in one list. Robots act on ticket replies,
  /// /region_state is their consistency check (RegionClient ignores a disagreement younger
  /// than its retry period), so this delays nothing a robot waits for. 0 = every change at
  /// once.
  double region_state_max_rate_hz = 0.0;
  /// Each reply goes to `/<robot>/ticket_reply` of the robot it answers (one reader) instead
  /// of `/ticket_reply` (every robot reads every reply: N robots' tickets times N readers).
  /// A reply falls back to /ticket_reply while that robot's reader has not matched yet (a
  /// robot's first ticket). Robots read both topics; tools that watch /ticket_reply see only
  /// those fallbacks. false = every reply on /ticket_reply.
  bool ticket_reply_per_robot = false;
  std::filesystem::path control_socket;  ///< Unix socket for `amr ctl`
  /// The server process's CPU priority, as nice(1): -20 (first) .. 19. Applied at start,
  /// before the DDS threads exist, so they inherit it. Below 0 the server's threads are
  /// woken ahead of other work on a busy machine (a site PC running more than the server);
  /// needs root or CAP_SYS_NICE, else a warning and 0. Not real-time scheduling: a server
  /// that spins cannot starve the machine.
  int nice = 0;
  DashboardConfig dashboard;
};

/// Loads and validates a traffic server config; throws config::ConfigError listing every
/// problem (file, key path, expected, got).
TrafficConfig load_traffic_config(const std::filesystem::path& path);

/// Default control socket: $XDG_RUNTIME_DIR/amr-traffic-server.sock or /tmp/....
std::filesystem::path default_control_socket();

}  // namespace amr::traffic
