#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

namespace amr::tools::fleet_load {

struct LoadOptions {
  int robots = 10;
  double rate_hz = 10.0;          ///< pose rate per robot
  double seconds = 20.0;          ///< measured time (after every robot has matched)
  double tickets_per_s = 0.1;     ///< reserves per robot per second (each released after 1 s)
  std::string profile = "local";  ///< local: simple discovery; discovery: Fast DDS discovery server
  int domain = 0;
  double match_timeout_s = 60.0;
  double min_available_mb = 2048.0;  ///< a run stops when MemAvailable falls below this
  std::filesystem::path server;      ///< amr-traffic-server binary
  std::filesystem::path discovery;   ///< fast-discovery-server binary (profile discovery)
  std::string relay_extra;           ///< extra traffic.yaml lines (e.g. relay_max_rate_hz: 5)
  double relay_radius_m = 0.0;       ///< the server's relay_radius_m (also in relay_extra)
  double relay_rate_hz = 10.0;       ///< the server's heartbeat (also in relay_extra when set)
  /// spread: robot k of a fixed shuffled order writes k/N of a period after the first;
  /// burst: all at once each period.
  std::string pose_phase = "spread";
  int server_nice = 0;             ///< the server's `nice` (also in relay_extra when set)
  bool replies_per_robot = false;  ///< the server's ticket_reply_per_robot (also in relay_extra)
};

/// One load run against a fresh amr-traffic-server process: the figures of DESIGN.md's
/// "Fleet load" object ("robots", "rate_hz", "seconds", "profile", "ticket_rtt_ms", "relay_ms",
/// "server_cpu_percent", "server_rss_mb", "bytes_per_s_per_robot", "matched_s", "lost") plus
/// detail ("tickets", "relay_samples", "stale_robots"). Throws std::runtime_error when the
/// server does not start or the fleet does not match within match_timeout_s.
nlohmann::json run_fleet_load(const LoadOptions& options);

}  // namespace amr::tools::fleet_load
