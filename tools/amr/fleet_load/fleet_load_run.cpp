#include "fleet_load_run.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <memory>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include "../latency/server_process.hpp"
#include "amr/comm/raw_latency.hpp"
#include "amr/traffic/control_channel.hpp"
#include "load_robot.hpp"
#include "proc_usage.hpp"

namespace amr::tools::fleet_load {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string robot_id(int i) {
  std::ostringstream o;
  o << "load_" << (i < 10 ? "00" : i < 100 ? "0" : "") << i;
  return o.str();
}

/// One 1 m square region per four robots, away from the robots' circles; robot i reserves
/// the region of its group and the next one in turn, so requests meet and queue.
int region_count(int robots) {
  return std::max(1, robots / 4);
}

std::string region_id(int k) {
  return "load_region_" + std::to_string(k);
}

void write_site(const fs::path& dir, const LoadOptions& o, const std::string& discovery_server) {
  std::ofstream regions(dir / "regions.yaml");
  regions << "regions:\n";
  for (int k = 0; k < region_count(o.robots); ++k) {
    const double x = 100.0 + 3.0 * k;
    regions << "  - {id: " << region_id(k) << ", polygon: [[" << x << ", 100], [" << x + 1
            << ", 100], [" << x + 1 << ", 101], [" << x << ", 101]], margin: 0.5}\n";
  }
  std::ofstream site(dir / "traffic.yaml");
  site << "comm: {domain_id: " << o.domain << ", transport: local";
  if (!discovery_server.empty()) {
    site << ", discovery_server: \"" << discovery_server << "\"";
  }
  site << "}\nregions: regions.yaml\ncontrol_socket: ctl.sock\nrobots: [";
  for (int i = 0; i < o.robots; ++i) {
    site << (i == 0 ? "" : ", ") << robot_id(i);
  }
  site << "]\n" << o.relay_extra << "\n";
}

nlohmann::json stats_json(const comm::LatencyStats& s, bool with_max) {
  nlohmann::json j{{"p50", s.p50_ms}, {"p99", s.p99_ms}};
  if (with_max) {
    j["max"] = s.max_ms;
  }
  return j;
}

}  // namespace

nlohmann::json run_fleet_load(const LoadOptions& o) {
  TempFolder dir;
  std::unique_ptr<ServerProcess> discovery;
  std::string discovery_server;
  if (o.profile == "discovery") {
    // A port of this run's own, so runs in parallel (or a site's server on 11811) do not
    // meet; below 7400, where no DDS domain has its well-known ports.
    static int run = 0;
    const int port = 6000 + static_cast<int>(::getpid() % 170) * 8 + run++ % 8;
    discovery_server = "127.0.0.1:" + std::to_string(port);
    discovery = std::make_unique<ServerProcess>(
        o.discovery,
        std::vector<std::string>{"-i", "0", "-l", "127.0.0.1", "-p", std::to_string(port)},
        dir.path() / "discovery.log");
    std::this_thread::sleep_for(500ms);
    if (!discovery->running()) {
      throw std::runtime_error("fast-discovery-server did not start:\n" + discovery->log_tail());
    }
  } else if (o.profile != "local") {
    throw std::runtime_error("profile: expected local or discovery, got \"" + o.profile + "\"");
  }
  write_site(dir.path(), o, discovery_server);
  ServerProcess server(o.server, dir.path() / "traffic.yaml", dir.path() / "server.log");
  const auto up_deadline = Clock::now() + 15s;
  while (!traffic::control_request(dir.path() / "ctl.sock", "status", 200ms).ok()) {
    if (!server.running() || Clock::now() > up_deadline) {
      throw std::runtime_error("amr-traffic-server did not come up:\n" + server.log_tail());
    }
    std::this_thread::sleep_for(50ms);
  }

  config::CommConfig comm;
  comm.domain_id = o.domain;
  comm.transport = "local";
  comm.discovery_server = discovery_server;
  const auto t0 = Clock::now();
  const auto session = static_cast<std::uint64_t>(realtime_ns());
  std::vector<std::unique_ptr<LoadRobot>> robots;
  const int regions = region_count(o.robots);
  // Every participant holds discovery state for every other one and a shared-memory segment
  // of its own: at some N this process would exhaust the machine (swapless: the OOM killer
  // picks a victim). Stop first, with the figure.
  const auto guard_memory = [&](const char* when) {
    const auto avail = mem_available_mb();
    if (avail && *avail < o.min_available_mb) {
      throw std::runtime_error("stopped " + std::string(when) + ": MemAvailable " +
                               std::to_string(static_cast<long>(*avail)) + " MiB < " +
                               std::to_string(static_cast<long>(o.min_available_mb)) +
                               " MiB (this process holds " + std::to_string(robots.size()) +
                               " robot participants, RSS " +
                               std::to_string(static_cast<long>(own_rss_mb())) + " MiB)");
    }
  };
  for (int i = 0; i < o.robots; ++i) {
    guard_memory("creating robots");
    std::vector<std::string> mine{region_id((i / 4) % regions), region_id((i / 4 + 1) % regions)};
    auto r =
        LoadRobot::create(comm, robot_id(i), i, std::move(mine), session + i, o.relay_radius_m);
    if (!r) {
      throw std::runtime_error(r.error().message);
    }
    robots.push_back(std::move(*r));
  }
  const double created_s = seconds_since(t0);  // part of matched_s: this process's own work

  // One driver thread writes every robot's pose at the rate and its tickets; the figures
  // come from the listeners. Spread: each robot at its own phase of the period, as robots
  // with independent timers are; burst: all at the start of it.
  std::atomic<bool> stop{false};
  std::atomic<bool> tickets_on{false};
  std::atomic<std::uint64_t> write_failures{0};
  std::jthread driver([&] {
    const auto period = std::chrono::duration<double>(1.0 / o.rate_hz);
    const bool spread = o.pose_phase == "spread";
    const auto slot = std::chrono::duration_cast<Clock::duration>(period) /
                      static_cast<Clock::rep>(std::max<std::size_t>(robots.size(), 1));
    // Spread: in a fixed shuffled order, so robots that write one after the other are not
    // also neighbours on the grid (which would let the relay batch them unrealistically).
    std::vector<std::size_t> order(robots.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    if (spread) {
      std::shuffle(order.begin(), order.end(), std::minstd_rand(20261224U));
    }
    auto next = Clock::now();
    while (!stop.load()) {
      for (std::size_t k = 0; k < order.size(); ++k) {
        const std::size_t i = order[k];
        if (spread) {
          std::this_thread::sleep_until(next + slot * static_cast<Clock::rep>(k));
        }
        const double t = seconds_since(t0);
        if (!robots[i]->publish_pose(t)) {
          write_failures.fetch_add(1);
        }
        // Off: no new reserves, but what is held is still released after its second.
        const double rate = tickets_on.load() ? o.tickets_per_s : 0.0;
        if (!robots[i]->tick_tickets(t, rate, 1.0)) {
          write_failures.fetch_add(1);
        }
      }
      next += std::chrono::duration_cast<Clock::duration>(period);
      std::this_thread::sleep_until(next);
    }
  });
  // Stops the driver before `robots` goes, on every way out (a throw included).
  struct StopDriver {
    std::atomic<bool>& stop;
    std::jthread& driver;
    ~StopDriver() {
      stop.store(true);
      if (driver.joinable()) {
        driver.join();
      }
    }
  } stop_on_exit{stop, driver};
  const auto stop_driver = [&] {
    stop.store(true);
    driver.join();
  };
  const auto wait_watching_memory = [&](std::chrono::duration<double> d, const char* when) {
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(d);
    while (Clock::now() < until) {
      guard_memory(when);
      std::this_thread::sleep_for(std::min<Clock::duration>(100ms, until - Clock::now()));
    }
  };

  const auto size = static_cast<std::size_t>(o.robots);
  while (!std::all_of(robots.begin(), robots.end(),
                      [&](const auto& r) { return r->sees_whole_fleet(size); })) {
    if (seconds_since(t0) > o.match_timeout_s || !server.running()) {
      std::size_t ok = 0;
      std::size_t fewest = size;
      for (const auto& r : robots) {
        ok += r->sees_whole_fleet(size) ? 1 : 0;
        fewest = std::min(fewest, r->alive_seen());
      }
      throw std::runtime_error(
          std::to_string(ok) + " of " + std::to_string(o.robots) +
          " robots saw the whole fleet after " +
          std::to_string(static_cast<int>(o.match_timeout_s)) + " s (the worst saw " +
          std::to_string(fewest) + " alive)" +
          (server.running() ? "" : "; the server exited:\n" + server.log_tail()));
    }
    guard_memory("matching");
    std::this_thread::sleep_for(20ms);
  }
  const double matched_s = seconds_since(t0);
  wait_watching_memory(1s, "settling");  // the first relay burst of discovery is over

  for (auto& r : robots) {
    r->start_measuring();
  }
  tickets_on.store(true);
  const auto cpu0 = read_proc_usage(server.pid());
  const auto m0 = Clock::now();
  wait_watching_memory(std::chrono::duration<double>(o.seconds), "measuring");
  const auto cpu1 = read_proc_usage(server.pid());
  const double window_s = seconds_since(m0);
  tickets_on.store(false);
  // The last reserves are released after their second; replies get two seconds.
  wait_watching_memory(2s, "waiting for the last replies");
  const double counted_s = seconds_since(m0);
  std::vector<double> rtt;
  std::vector<double> out;
  std::vector<double> relay;
  std::uint64_t bytes = 0;
  std::uint64_t fleet_bytes = 0;
  std::uint64_t reply_bytes = 0;
  std::uint64_t state_bytes = 0;
  std::uint64_t lists = 0;
  std::uint64_t sent = 0;
  std::uint64_t unanswered = 0;
  std::uint64_t stale = 0;
  const std::int64_t now = realtime_ns();
  // A robot outside every near list is relayed by the heartbeat alone: allow two of its
  // periods (and at least a second) before its newest pose counts as lost.
  const auto stale_after_ns =
      static_cast<std::int64_t>(1e9 * std::max(1.0, 2.0 / std::max(o.relay_rate_hz, 1e-3)));
  for (auto& r : robots) {
    RobotFigures f = r->finish(now, stale_after_ns);
    rtt.insert(rtt.end(), f.ticket_rtt_ms.begin(), f.ticket_rtt_ms.end());
    out.insert(out.end(), f.ticket_out_ms.begin(), f.ticket_out_ms.end());
    relay.insert(relay.end(), f.relay_ms.begin(), f.relay_ms.end());
    bytes += f.bytes_received;
    fleet_bytes += f.fleet_bytes;
    reply_bytes += f.reply_bytes;
    state_bytes += f.state_bytes;
    lists += f.fleet_lists;
    sent += f.tickets_sent;
    unanswered += f.tickets_unanswered;
    stale += f.stale_robots;
  }
  stop_driver();
  robots.clear();

  nlohmann::json j;
  j["robots"] = o.robots;
  j["rate_hz"] = o.rate_hz;
  j["seconds"] = o.seconds;
  j["profile"] = o.profile;
  j["relay_radius_m"] = o.relay_radius_m;
  j["pose_phase"] = o.pose_phase;
  j["server_nice"] = o.server_nice;
  j["replies_per_robot"] = o.replies_per_robot;
  j["ticket_rtt_ms"] = stats_json(comm::summarize_latency(std::move(rtt)), true);
  j["ticket_to_reply_write_ms"] = stats_json(comm::summarize_latency(std::move(out)), true);
  j["relay_ms"] = stats_json(comm::summarize_latency(std::move(relay)), false);
  j["server_cpu_percent"] = cpu0 && cpu1 ? 100.0 * (cpu1->cpu_s - cpu0->cpu_s) / window_s : -1.0;
  j["server_rss_mb"] = cpu1 ? cpu1->rss_mb : -1.0;
  j["bytes_per_s_per_robot"] = static_cast<double>(bytes) / counted_s / o.robots;
  const auto per_robot_s = [&](std::uint64_t b) {
    return static_cast<double>(b) / counted_s / o.robots;
  };
  j["bytes_per_s_per_robot_by_topic"] = {{"fleet", per_robot_s(fleet_bytes)},
                                         {"ticket_reply", per_robot_s(reply_bytes)},
                                         {"region_state", per_robot_s(state_bytes)}};
  j["fleet_lists_per_s_per_robot"] = static_cast<double>(lists) / counted_s / o.robots;
  j["matched_s"] = matched_s;
  j["created_s"] = created_s;
  j["lost"] = unanswered + stale + write_failures.load();
  j["tickets"] = {{"sent", sent}, {"unanswered", unanswered}};
  j["stale_robots"] = stale;
  j["write_failures"] = write_failures.load();
  return j;
}

}  // namespace amr::tools::fleet_load
