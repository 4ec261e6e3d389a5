#include "world_only_fleet.hpp"

#include <csignal>
#include <fstream>
#include <sstream>
#include <thread>

#include "amr/config/regions_config.hpp"
#include "amr/hal/socket_can_bus.hpp"
#include "amr/traffic/control_channel.hpp"

namespace amr::hil {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

fs::path bin(const std::string& name) {
  return fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "bin" / name;
}

bool contains(const Process& p, const std::string& needle) {
  return p.output().find(needle) != std::string::npos;
}

std::vector<std::vector<std::string>> command_lines(const fs::path& file) {
  std::vector<std::vector<std::string>> out;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::vector<std::string> argv;
    for (std::string w; words >> w;) {
      argv.push_back(w);
    }
    if (!argv.empty()) {
      argv[0] = bin(argv[0]).string();  // by name in the file: from this build here
      out.push_back(std::move(argv));
    }
  }
  return out;
}

/// iproute2's binary `name` (ip, tc): busybox has applets of both without netns or netem,
/// and scripts/hil-vm packs the real ones under their host paths.
std::string iproute2(const std::string& name) {
  for (const char* dir : {"/usr/sbin/", "/usr/bin/", "/sbin/", "/bin/"}) {
    std::error_code ec;
    const fs::path p = fs::canonical(fs::path(dir) / name, ec);
    if (!ec && p.filename() != "busybox") {
      return p.string();
    }
  }
  return name;
}

std::vector<std::string> in_server_netns(std::vector<std::string> argv) {
  argv.insert(argv.begin(), {iproute2("ip"), "netns", "exec", kServerNetns});
  return argv;
}

/// The robots' end and the server's end of the veth: tc's argv for `args` on each.
std::vector<std::vector<std::string>> tc_on_both_ends(const std::vector<std::string>& args,
                                                      bool with_dev_after_first = true) {
  std::vector<std::vector<std::string>> out;
  for (const char* dev : {kRobotVeth, kServerVeth}) {
    std::vector<std::string> argv{iproute2("tc")};
    for (std::size_t i = 0; i < args.size(); ++i) {
      argv.push_back(args[i]);
      if (i == 1 && with_dev_after_first) {  // "qdisc replace" -> "qdisc replace dev X"
        argv.push_back("dev");
        argv.push_back(dev);
      }
    }
    out.push_back(dev == std::string(kServerVeth) ? in_server_netns(std::move(argv))
                                                  : std::move(argv));
  }
  return out;
}

}  // namespace

std::pair<int, std::string> run_command(const std::vector<std::string>& argv, const fs::path& log) {
  Process p(argv, log);
  if (!p.started()) {
    return {-1, "cannot start " + argv.front()};
  }
  const int rc = p.wait_for(30s);
  std::string line;
  for (const auto& a : argv) {
    line += (line.empty() ? "" : " ") + a;
  }
  return {rc, line + ": " + p.output()};
}

bool wait_until(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    if (pred()) {
      return true;
    }
    std::this_thread::sleep_for(50ms);
  }
  return pred();
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

WorldOnlyFleet::WorldOnlyFleet(FleetOptions options) : options_(std::move(options)) {}

WorldOnlyFleet::~WorldOnlyFleet() {
  // Processes first (their destructors kill what still runs), then the namespace: deleting it
  // deletes the server's end of the veth and with it the robots' end.
  robots_.clear();
  sim_.reset();
  server_.reset();
  if (netns_made_) {
    (void)run_command({iproute2("ip"), "netns", "delete", kServerNetns}, dir() / "netns-del.log");
  }
}

namespace {

/// The veth pair between the robots' namespace (this one) and the server's, each end with its
/// address and a multicast route (Fast DDS's discovery multicast, on the veth only).
::testing::AssertionResult make_server_netns(const fs::path& dir) {
  const std::string ip = iproute2("ip");
  const std::string ns = kServerNetns;
  const std::vector<std::vector<std::string>> steps{
      {ip, "netns", "add", ns},
      {ip, "link", "add", kRobotVeth, "type", "veth", "peer", "name", kServerVeth},
      {ip, "link", "set", kServerVeth, "netns", ns},
      {ip, "addr", "add", std::string(kRobotAddress) + "/24", "dev", kRobotVeth},
      {ip, "link", "set", kRobotVeth, "up"},
      {ip, "route", "add", "224.0.0.0/4", "dev", kRobotVeth},
      in_server_netns({ip, "addr", "add", std::string(kServerAddress) + "/24", "dev", kServerVeth}),
      in_server_netns({ip, "link", "set", kServerVeth, "up"}),
      in_server_netns({ip, "link", "set", "lo", "up"}),
      in_server_netns({ip, "route", "add", "224.0.0.0/4", "dev", kServerVeth}),
  };
  int n = 0;
  for (const auto& argv : steps) {
    const auto [rc, out] = run_command(argv, dir / ("netns" + std::to_string(++n) + ".log"));
    if (rc != 0) {
      return ::testing::AssertionFailure()
             << "setting up the server's network namespace: " << out << " (exit " << rc
             << "); this needs root, veth and iproute2: the HIL VM";
    }
  }
  return ::testing::AssertionSuccess();
}

}  // namespace

::testing::AssertionResult WorldOnlyFleet::start() {
  std::signal(SIGPIPE, SIG_IGN);
  for (const char* i : {"vcan0", "vcan1"}) {
    auto bus = hal::SocketCanBus::open(i);
    if (!bus.ok()) {
      return ::testing::AssertionFailure()
             << i << " is not usable here (" << bus.error().message
             << "); run this test through scripts/hil-vm, as ctest does";
    }
  }
  const fs::path scenario =
      test_support::source_dir() / "config" / "scenarios" / (options_.scenario + ".yaml");
  const fs::path overlay = dir_.write("robot_overlay.yaml", options_.overlay_yaml);
  std::vector<std::string> sim_argv{bin("amr").string(),
                                    "sim",
                                    "--world-only",
                                    "--scenario",
                                    scenario.string(),
                                    "--out",
                                    out().string(),
                                    "--domain",
                                    std::to_string(options_.domain),
                                    "--robot-overlay",
                                    overlay.string(),
                                    "--hold",
                                    "--no-video",
                                    "--ready-timeout",
                                    "300",
                                    "--truth-trace",
                                    (dir() / "truth.txt").string()};
  if (options_.server_netns) {
    netns_made_ = true;  // from the first step on: the destructor deletes what there is
    if (auto r = make_server_netns(dir()); !r) {
      return r;
    }
    if (!options_.netem.empty()) {
      if (auto r = netem(options_.netem); !r) {
        return r;
      }
    }
    sim_argv.insert(sim_argv.end(), {"--transport", "network", "--interfaces", kRobotAddress,
                                     "--server-interfaces", kServerAddress});
  }
  sim_ = std::make_unique<Process>(sim_argv, dir() / "sim.log");
  if (!wait_until([&] { return contains(*sim_, "world up") || sim_->wait_for(0ms) >= 0; }, 60s) ||
      !contains(*sim_, "world up")) {
    return ::testing::AssertionFailure() << "no world:\n" << sim_->output();
  }
  const auto commands = command_lines(out() / "launch" / "commands.txt");
  if (commands.size() < 2 || commands[0][0].find("amr-traffic-server") == std::string::npos) {
    return ::testing::AssertionFailure() << "launch/commands.txt:\n" << sim_->output();
  }
  const fs::path traffic_yaml = out() / "launch" / "traffic.yaml";
  if (options_.journal) {  // a top-level key after the simulator's (it writes none)
    std::ofstream(traffic_yaml, std::ios::app)
        << "journal: " << (dir() / "arbiter.journal").string() << "\n";
  }
  if (fs::exists(out() / "launch" / "regions.yaml")) {
    // Margins are in the file; 0.5 m (radius 0.3 + 0.2) only for a region without one.
    regions_ = config::load_regions_file(out() / "launch" / "regions.yaml", 0.5);
  }
  socket_ = (out() / "launch" / "traffic.sock").string();
  // Every ticket in the server's log with the server's time (tests read it).
  server_argv_ = commands[0];
  server_argv_.push_back("--log-tickets");
  if (options_.server_netns) {
    server_argv_ = in_server_netns(server_argv_);  // `ip netns exec` execs it: same pid
  }
  if (auto r = restart_server(); !r) {
    return r;
  }
  for (std::size_t i = 1; i < commands.size(); ++i) {
    auto argv = commands[i];
    argv.insert(argv.end(), options_.amrd_args.begin(), options_.amrd_args.end());
    for (std::size_t k = 0; k + 1 < argv.size(); ++k) {
      if (argv[k] == "--robot") {
        robot_ids_.push_back(argv[k + 1]);
      } else if (argv[k] == "--can") {
        robot_can_.push_back(argv[k + 1]);
      }
    }
    robots_.push_back(
        std::make_unique<Process>(argv, dir() / ("amrd" + std::to_string(i) + ".log")));
  }
  if (robot_ids_.size() != robots_.size() || robot_can_.size() != robots_.size()) {
    return ::testing::AssertionFailure() << "an amrd command line without --robot or --can";
  }
  for (auto& r : robots_) {
    if (!wait_until([&] { return contains(*r, "amrd: ready"); }, 300s)) {
      return ::testing::AssertionFailure() << "amrd not ready:\n" << logs();
    }
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult WorldOnlyFleet::restart_server() {
  if (server_) {
    earlier_server_logs_ += server_->output() + "\n--- (server restarted)\n";
  }
  ++server_runs_;
  server_ = std::make_unique<Process>(server_argv_,
                                      dir() / ("server" + std::to_string(server_runs_) + ".log"));
  if (!wait_until([&] { return control("status").has_value(); }, 60s)) {
    return ::testing::AssertionFailure() << "the server does not answer:\n" << server_->output();
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult WorldOnlyFleet::wait_run_finished(std::chrono::seconds timeout) {
  if (!wait_until([&] { return contains(*sim_, "run finished") || sim_->wait_for(0ms) >= 0; },
                  timeout) ||
      !contains(*sim_, "run finished")) {
    return ::testing::AssertionFailure() << "the run did not finish:\n" << logs();
  }
  return ::testing::AssertionSuccess();
}

nlohmann::json WorldOnlyFleet::metrics() const {
  std::ifstream in(out() / "metrics.json");
  nlohmann::json m;
  if (in.good()) {
    in >> m;
  }
  return m;
}

void WorldOnlyFleet::shut_down() {
  // The robots first (their wheels stop and the drives switch off on the emulated modules),
  // then the world, then the server.
  for (auto& r : robots_) {
    if (r->wait_for(0ms) < 0) {
      r->signal(SIGTERM);
    }
  }
  for (std::size_t i = 0; i < robots_.size(); ++i) {
    if (robots_[i]->output().find("amrd: ready") == std::string::npos) {
      continue;
    }
    const int rc = robots_[i]->wait_for(60s);
    if (rc == 128 + SIGKILL) {
      continue;  // killed by the test
    }
    EXPECT_EQ(rc, 0) << robots_[i]->output();
    EXPECT_TRUE(contains(*robots_[i], "shutdown: wheels stopped, drives disabled"))
        << robots_[i]->output();
  }
  sim_->signal(SIGTERM);
  EXPECT_EQ(sim_->wait_for(30s), 0) << sim_->output();
  server_->signal(SIGINT);
  EXPECT_EQ(server_->wait_for(20s), 0) << server_->output();
}

std::size_t WorldOnlyFleet::robot_index(const std::string& id) const {
  for (std::size_t i = 0; i < robot_ids_.size(); ++i) {
    if (robot_ids_[i] == id) {
      return i;
    }
  }
  return robot_ids_.size();
}

void WorldOnlyFleet::kill_robot(std::size_t i) {
  robots_.at(i)->signal(SIGKILL);
  (void)robots_.at(i)->wait_for(10s);
}

void WorldOnlyFleet::kill_server() {
  server_->signal(SIGKILL);
  (void)server_->wait_for(10s);
}

std::string WorldOnlyFleet::server_log() const {
  return earlier_server_logs_ + (server_ ? server_->output() : std::string());
}

std::optional<std::string> WorldOnlyFleet::control(const std::string& request) const {
  auto reply = traffic::control_request(socket_, request, 2000ms);
  if (!reply) {
    return std::nullopt;
  }
  return *reply;
}

std::optional<StatusRobot> WorldOnlyFleet::robot_status(const std::string& robot) const {
  const auto status = control("status");
  if (!status) {
    return std::nullopt;
  }
  std::istringstream in(*status);
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string id, x, y, yaw, alive;
    if (words >> id >> x >> y >> yaw >> alive && id == robot && x.rfind("x=", 0) == 0 &&
        y.rfind("y=", 0) == 0) {
      return StatusRobot{{std::stod(x.substr(2)), std::stod(y.substr(2))}, alive == "alive"};
    }
  }
  return std::nullopt;
}

std::optional<std::string> WorldOnlyFleet::holder(const std::string& region) const {
  const auto status = control("status");
  if (!status) {
    return std::nullopt;
  }
  std::istringstream in(*status);
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    std::string id, h;
    if (words >> id >> h && id == region && h.rfind("holder=", 0) == 0) {
      const std::string who = h.substr(7);
      return who == "-" ? std::string() : who;
    }
  }
  return std::nullopt;
}

const core::Region* WorldOnlyFleet::region(const std::string& id) const {
  for (const auto& r : regions_) {
    if (r.id == id) {
      return &r;
    }
  }
  return nullptr;
}

std::vector<TruthPose> WorldOnlyFleet::truth() const {
  std::vector<TruthPose> out;
  std::ifstream in(dir() / "truth.txt");
  for (std::string line; std::getline(in, line);) {
    std::istringstream words(line);
    long long ns = 0;
    TruthPose p;
    double yaw = 0.0;
    if (words >> ns >> p.robot >> p.position.x >> p.position.y >> yaw >> p.speed_m_s) {
      p.t = std::chrono::steady_clock::time_point(std::chrono::nanoseconds(ns));
      out.push_back(std::move(p));
    }
  }
  return out;
}

::testing::AssertionResult WorldOnlyFleet::netem(const std::string& spec) {
  std::vector<std::string> args{"qdisc", spec.empty() ? "del" : "replace", "root"};
  if (!spec.empty()) {
    args.push_back("netem");
    std::istringstream words(spec);
    for (std::string w; words >> w;) {
      args.push_back(w);
    }
  }
  int n = 0;
  for (const auto& argv : tc_on_both_ends(args)) {
    const auto [rc, out] = run_command(argv, dir() / ("tc" + std::to_string(++n) + ".log"));
    if (rc != 0) {
      return ::testing::AssertionFailure() << out << " (exit " << rc << ")";
    }
  }
  return ::testing::AssertionSuccess();
}

std::string WorldOnlyFleet::netem_stats() const {
  std::string all;
  int n = 0;
  for (const auto& argv : tc_on_both_ends({"-s", "qdisc", "show"}, false)) {
    std::vector<std::string> a = argv;
    a.push_back("dev");
    a.push_back(n == 0 ? kRobotVeth : kServerVeth);
    all += run_command(a, dir() / ("tc-stats" + std::to_string(++n) + ".log")).second + "\n";
  }
  return all;
}

std::pair<long, long> WorldOnlyFleet::netem_dropped_sent() const {
  // " Sent 852 bytes 10 pkt (dropped 0, overlimits 0 requeues 0)", once per qdisc.
  long dropped = 0, sent = 0;
  const std::string stats = netem_stats();
  for (auto p = stats.find(" Sent "); p != std::string::npos; p = stats.find(" Sent ", p + 1)) {
    std::istringstream words(stats.substr(p));
    std::string w_sent, w_bytes, w_pkt, w_dropped;
    long bytes = 0, pkts = 0, drops = 0;
    if (words >> w_sent >> bytes >> w_bytes >> pkts >> w_pkt >> w_dropped >> drops) {
      sent += pkts;
      dropped += drops;
    }
  }
  return {dropped, sent};
}

std::string WorldOnlyFleet::logs() const {
  const auto status = control("status");
  std::string all = "--- amr sim\n" + sim_->output() + "\n--- server\n" + server_log() +
                    "\n--- amr ctl status\n" + status.value_or("no reply");
  for (std::size_t i = 0; i < robots_.size(); ++i) {
    all += "\n--- amrd " + std::to_string(i + 1) + "\n" + robots_[i]->output();
  }
  return all;
}

}  // namespace amr::hil
