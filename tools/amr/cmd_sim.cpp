// amr sim: the fleet simulator on the real code paths (see sim/ and docs/simulator.md).
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <iostream>

#include "amr/comm/dds_ports.hpp"
#include "amr/comm/inprocess_bus.hpp"
#include "amr/config/comm_config.hpp"
#include "amr/config/config_error.hpp"
#include "amr/costmap/map_io.hpp"
#include "amr/dashboard/live_dashboard.hpp"
#include "amr/sim/fleet_sim.hpp"
#include "amr/sim/world_only.hpp"
#include "args.hpp"
#include "command_registry.hpp"
#include "server_node.hpp"

namespace amr {
namespace {

constexpr const char* kDefaultSimDashboard = "127.0.0.1:8080";

constexpr const char* kUsage =
    "usage: amr sim --scenario FILE --out DIR [--comm inproc|dds] [--speed X]\n"
    "               [--params dwa.yaml] [--domain N] [--no-video] [--no-pictures] [--quiet]\n"
    "               [--trace FILE] [--snapshots T1,T2,..] [--dashboard HOST:PORT|off]\n"
    "       amr sim --world-only --scenario FILE --out DIR [--can ROBOT=IF,...] [--domain N]\n"
    "               [--robot-overlay FILE] [--ready-timeout S] [--hold] [--no-video]\n"
    "               [--transport local|network --interfaces IP,... [--server-interfaces IP,...]]\n"
    "               [--truth-trace FILE] [--quiet]\n"
    "  Runs a scenario: the traffic server and every robot (RobotNode: control loop and CAN\n"
    "  driver against emulated wheel modules, AMCL on simulated lidar, layered costmaps, A*,\n"
    "  DWA, region tickets). Writes DIR/metrics.json, final.png, costmap_<robot>_<t>.png and\n"
    "  run.avi. --comm inproc (default): lockstep and deterministic. --comm dds: real Fast DDS\n"
    "  participants (local profile, domain --domain, default 77), paced at --speed x real time,\n"
    "  with the site's live dashboard on --dashboard (default 127.0.0.1:8080; port 0 = any free;\n"
    "  off = none; its address is printed; docs/dashboard.md).\n"
    "  --params: a dwa.yaml that replaces every robot's dwa: section (tuning).\n"
    "  --no-pictures: metrics.json only (no final.png, no costmap pictures).\n"
    "  --snapshots T1,T2,..: sim times of the costmap pictures (default 5,15,30).\n"
    "  --trace FILE: a line per change of a robot's state, what it waits for, the regions\n"
    "  it may enter or its newest problem (sim time, true pose): how a run got stuck.\n"
    "  --world-only: only the world; the robots are amrd processes and the traffic server an\n"
    "  amr-traffic-server process (real time, Fast DDS, local profile). Writes their files to\n"
    "  DIR/launch (commands.txt has the command lines) and prints the commands; emulates each\n"
    "  robot's wheel modules on its SocketCAN interface (--can, default robot i on vcan<i>),\n"
    "  publishes its lidar on /<robot>/scan, sends its plan as goals and writes the same\n"
    "  outputs. --robot-overlay: a partial robot.yaml merged over each robot's config.\n"
    "  --hold: after the run keep modules and lidar up until SIGINT/SIGTERM, so the\n"
    "  robots can be stopped cleanly first. Needs vcan: scripts/hil-vm provides it.\n"
    "  --transport: the DDS profile of the simulator and of every launch file (default local:\n"
    "  shared memory + UDP on 127.0.0.1); network: UDPv4 on --interfaces (the simulator's and\n"
    "  the robots' IPv4 addresses) and, for the server, --server-interfaces (default: the same),\n"
    "  e.g. a server in a network namespace of its own behind a veth pair.\n"
    "  --truth-trace: every true pose (10 ms steps) as \"<steady_ns> <robot> <x> <y> <yaw> "
    "<v>\".\n";

std::atomic<bool> g_stop{false};
void on_stop_signal(int) {
  g_stop.store(true);
}

// The scenario's world, masks and regions as the traffic server's files. Regions may be
// inline in the scenario, so the region source hands out the scenario's parsed list.
traffic::TrafficConfig server_config(const sim::Scenario& s, int domain) {
  traffic::TrafficConfig c;
  c.comm.domain_id = domain;
  c.map = s.map;
  c.prohibition_mask = s.prohibition_mask.value_or(std::filesystem::path{});
  c.lane_mask = s.lane_mask.value_or(std::filesystem::path{});
  c.regions = s.regions.empty() ? std::filesystem::path{} : s.file;
  for (const auto& r : s.robots) {
    c.robots.push_back(r.id);
  }
  if (!s.robots.empty()) {
    c.robot_radius_m = s.robots.front().radius_m;
  }
  c.arbiter.contention_window_s = sim::kScenarioContentionWindowS;
  c.relay_rate_hz = 10.0;
  // The simulator steps the server once per exchange: it keeps the fixed 10 Hz relay its
  // experiments were run with (an event-driven relay would publish once per robot per step).
  c.relay_on_pose = false;
  return c;
}

traffic::MapSources map_sources(const sim::Scenario& s) {
  traffic::MapSources src;
  src.grid8 = [](const std::filesystem::path& p) -> core::Result<core::Grid<std::uint8_t>> {
    auto loaded = costmap::load_map(p);
    if (!loaded) {
      return loaded.error();
    }
    return std::move(loaded->costs);
  };
  src.grid16 = [](const std::filesystem::path& p) { return costmap::load_lane_mask(p); };
  src.regions = [regions = s.regions](
                    const std::filesystem::path&) -> core::Result<std::vector<core::Region>> {
    return regions;
  };
  return src;
}

/// Lockstep: one InProcessBus; exchange() delivers until nothing is left, with the server's
/// event handling and tick in between, so a run repeats bit for bit.
class InprocTransport final : public sim::SimTransport {
 public:
  static core::Result<std::unique_ptr<InprocTransport>> make(const sim::Scenario& s,
                                                             const core::Clock& clock) {
    auto t = std::unique_ptr<InprocTransport>(new InprocTransport());
    auto port = t->bus_.make_server_port();
    if (!port) {
      return port.error();
    }
    t->server_port_ = std::move(*port);
    t->server_ = std::make_unique<tools::TrafficServerNode>(server_config(s, 0), map_sources(s),
                                                            *t->server_port_, clock);
    if (auto st = t->server_->start(); !st) {
      return st.error();
    }
    return t;
  }
  core::Result<std::unique_ptr<comm::RobotPort>> make_robot_port(const std::string& id) override {
    return bus_.make_robot_port(id);
  }
  void exchange() override {
    (void)bus_.pump();
    (void)server_->process_events();
    server_->tick();
    (void)bus_.pump();
  }
  bool realtime() const noexcept override { return false; }

 private:
  InprocTransport() = default;
  comm::InProcessBus bus_;
  std::unique_ptr<comm::ServerPort> server_port_;
  std::unique_ptr<tools::TrafficServerNode> server_;
};

/// Real Fast DDS: one participant for the server and one per robot, local transport profile.
class DdsTransport final : public sim::SimTransport {
 public:
  static core::Result<std::unique_ptr<DdsTransport>> make(const sim::Scenario& s,
                                                          const core::Clock& clock, int domain) {
    auto t = std::unique_ptr<DdsTransport>(new DdsTransport());
    t->comm_.domain_id = domain;
    t->comm_.transport = "local";
    auto port = comm::make_dds_server_port(t->comm_);
    if (!port) {
      return port.error();
    }
    t->server_port_ = std::move(*port);
    t->server_ = std::make_unique<tools::TrafficServerNode>(
        server_config(s, domain), map_sources(s), *t->server_port_, clock);
    if (auto st = t->server_->start(); !st) {
      return st.error();
    }
    return t;
  }
  core::Result<std::unique_ptr<comm::RobotPort>> make_robot_port(const std::string& id) override {
    return comm::make_dds_robot_port(comm_, id);
  }
  core::Result<std::unique_ptr<comm::DaemonPort>> make_daemon_port(const std::string& id) override {
    return comm::make_dds_daemon_port(comm_, id);
  }
  void exchange() override {
    (void)server_->process_events();
    server_->tick();
  }
  bool realtime() const noexcept override { return true; }

  /// The site's dashboard on `address` for the run (view only: the scenario drives the
  /// robots). A dashboard that cannot start is said and the run goes on without it.
  void start_dashboard(const std::string& address) {
    auto where = dashboard::parse_address(address, "--dashboard");
    auto site = comm::make_dds_site_port(comm_, "amr_sim_dashboard");
    auto ops = comm::make_dds_operator_port(comm_, "amr_sim_dashboard_operator");
    if (!where || !site || !ops) {
      std::cerr << "amr sim: no dashboard: "
                << (!where  ? where.error()
                    : !site ? site.error()
                            : ops.error())
                       .message
                << "\n";
      return;
    }
    dashboard::HttpOptions http;
    http.host = where->first;
    http.port = where->second;
    http.web_root = dashboard::default_web_root();
    auto live = std::make_unique<dashboard::LiveDashboard>(std::move(*site), std::move(*ops), http);
    if (auto ok = live->start(); !ok) {
      std::cerr << "amr sim: no dashboard: " << ok.error().message << "\n";
      return;
    }
    std::cerr << "amr sim: dashboard at " << live->url() << std::endl;
    dashboard_ = std::move(live);
  }

 private:
  DdsTransport() = default;
  config::CommConfig comm_;
  std::unique_ptr<dashboard::LiveDashboard> dashboard_;
  std::unique_ptr<comm::ServerPort> server_port_;
  std::unique_ptr<tools::TrafficServerNode> server_;
};

int run_world_only(const tools::Args& args, const sim::Scenario& scenario, const sim::World& world,
                   int domain) {
  auto can = sim::parse_can_map(args.get_or("can", ""), scenario);
  if (!can) {
    throw tools::UsageError(can.error().message);
  }
  const double ready_timeout = args.number_or("ready-timeout", 120.0);
  if (!(ready_timeout > 0.0)) {
    throw tools::UsageError("--ready-timeout: expected a number of seconds > 0");
  }
  sim::WorldOnlyOptions o;
  o.out_dir = args.required("out");
  o.domain_id = domain;
  o.can = std::move(*can);
  o.ready_timeout_s = ready_timeout;
  o.robot_overlay = args.get_or("robot-overlay", "");
  o.transport = args.get_or("transport", "local");
  o.interfaces = args.list_or("interfaces", {});
  o.server_interfaces = args.list_or("server-interfaces", {});
  o.truth_trace = args.get_or("truth-trace", "");
  sim::LaunchOptions check;
  check.transport = o.transport;
  check.interfaces = o.interfaces;
  check.server_interfaces = o.server_interfaces;
  if (auto c = sim::launch_comm(check, true); !c) {
    throw tools::UsageError("--transport: " + c.error().message);
  }
  o.video = !args.flag("no-video");
  o.hold = args.flag("hold");
  o.stop = &g_stop;
  o.on_launch = [](const sim::Launch& l) {
    std::cerr << "amr sim: world up; start the traffic server and the robots ("
              << l.commands.string() << "):\n";
    std::ifstream in(l.commands);
    for (std::string line; std::getline(in, line);) {
      std::cerr << "  " << line << "\n";
    }
  };
  o.on_finished = [hold = o.hold](const sim::Metrics& m) {
    std::cout << sim::to_json(m) << std::endl;
    if (hold) {
      std::cerr << "amr sim: run finished; holding the world until SIGINT/SIGTERM" << std::endl;
    }
  };
  if (!args.flag("quiet")) {
    o.progress = [](const std::string& line) { std::cerr << line << "\n"; };
  }
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGTERM, on_stop_signal);
  auto metrics = sim::run_world_only(scenario, world, o);
  if (!metrics) {
    std::cerr << "amr sim: " << metrics.error().message << "\n";
    return 1;
  }
  return 0;
}

int run_sim(std::span<const std::string> argv) {
  const tools::Args args(argv,
                         {"scenario", "out", "comm", "speed", "params", "domain", "can",
                          "ready-timeout", "robot-overlay", "transport", "interfaces",
                          "server-interfaces", "truth-trace", "trace", "snapshots", "dashboard"},
                         {"no-video", "no-pictures", "quiet", "world-only", "hold"});
  const bool world_only = args.flag("world-only");
  if (world_only) {
    if (args.flag("no-pictures")) {
      throw tools::UsageError("--no-pictures: not with --world-only");
    }
    for (const char* opt : {"comm", "speed", "params", "trace", "snapshots"}) {
      if (args.get(opt)) {
        throw tools::UsageError(std::string("--") + opt +
                                ": not with --world-only (the robots run in amrd, in real "
                                "time; give amrd --dwa for DWA parameters)");
      }
    }
  } else {
    for (const char* opt : {"can", "ready-timeout", "robot-overlay", "transport", "interfaces",
                            "server-interfaces", "truth-trace"}) {
      if (args.get(opt)) {
        throw tools::UsageError(std::string("--") + opt + ": only with --world-only");
      }
    }
    if (args.flag("hold")) {
      throw tools::UsageError("--hold: only with --world-only");
    }
  }
  const std::filesystem::path scenario_file = args.required("scenario");
  const std::filesystem::path out = args.required("out");
  const std::string mode = args.get_or("comm", "inproc");
  if (mode != "inproc" && mode != "dds") {
    throw tools::UsageError("--comm: expected inproc or dds, got \"" + mode + "\"");
  }
  if (args.get("dashboard") && mode != "dds") {
    throw tools::UsageError("--dashboard: only with --comm dds (lockstep runs faster than a page)");
  }
  const double speed = args.number_or("speed", 1.0);
  if (!(speed > 0.0)) {
    throw tools::UsageError("--speed: expected a number > 0");
  }
  const long long domain = args.integer_or("domain", 77);
  if (!amr::config::valid_domain_id(domain)) {
    throw tools::UsageError(std::string("--domain: expected ") + amr::config::kDomainIdRange);
  }

  sim::Scenario scenario;
  try {
    scenario = sim::load_scenario(scenario_file);
  } catch (const config::ConfigError& e) {
    std::cerr << "amr sim: " << e.what() << "\n";
    return 1;
  }
  auto world = sim::load_world(scenario);
  if (!world) {
    std::cerr << "amr sim: " << world.error().message << "\n";
    return 1;
  }
  if (world_only) {
    return run_world_only(args, scenario, *world, static_cast<int>(domain));
  }
  core::SimClock clock;
  std::unique_ptr<sim::SimTransport> transport;
  if (mode == "inproc") {
    auto t = InprocTransport::make(scenario, clock);
    if (!t) {
      std::cerr << "amr sim: traffic server: " << t.error().message << "\n";
      return 1;
    }
    transport = std::move(*t);
  } else {
    auto t = DdsTransport::make(scenario, clock, static_cast<int>(domain));
    if (!t) {
      std::cerr << "amr sim: traffic server: " << t.error().message << "\n";
      return 1;
    }
    if (const std::string d = args.get_or("dashboard", kDefaultSimDashboard); d != "off") {
      (*t)->start_dashboard(d);
    }
    transport = std::move(*t);
  }

  sim::FleetSimOptions options;
  options.out_dir = out;
  options.speed = speed;
  if (const auto p = args.get("params")) {
    options.dwa_params = *p;
  }
  options.video = !args.flag("no-video") && !args.flag("no-pictures");
  options.pictures = !args.flag("no-pictures");
  if (const auto p = args.get("trace")) {
    options.trace = *p;
  }
  if (args.has("snapshots")) {
    options.snapshot_times_s.clear();
    for (const std::string& t : args.list_or("snapshots", {})) {
      char* end = nullptr;
      const double v = std::strtod(t.c_str(), &end);
      if (end == t.c_str() || *end != '\0' || !(v >= 0.0)) {
        throw tools::UsageError(
            "--snapshots: expected sim times in s (>= 0) separated by "
            "commas, got \"" +
            t + "\"");
      }
      options.snapshot_times_s.push_back(v);
    }
    std::sort(options.snapshot_times_s.begin(), options.snapshot_times_s.end());
  }
  if (!args.flag("quiet")) {
    options.progress = [](const std::string& line) { std::cerr << line << "\n"; };
  }
  auto metrics = sim::run_fleet_sim(scenario, *world, *transport, clock, options);
  if (!metrics) {
    std::cerr << "amr sim: " << metrics.error().message << "\n";
    return 1;
  }
  std::cout << sim::to_json(*metrics) << "\n";
  return 0;
}

}  // namespace
}  // namespace amr

AMR_REGISTER_COMMAND(sim, "fleet simulator: a scenario on the real code paths", amr::kUsage,
                     amr::run_sim);
