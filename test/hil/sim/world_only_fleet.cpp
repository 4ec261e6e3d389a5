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

}  // namespace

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
  sim_ = std::make_unique<Process>(
      std::vector<std::string>{bin("amr").string(), "sim", "--world-only", "--scenario",
                               scenario.string(), "--out", out().string(), "--domain",
                               std::to_string(options_.domain), "--robot-overlay", overlay.string(),
                               "--hold", "--no-video", "--ready-timeout", "300"},
      dir() / "sim.log");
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
  if (auto r = restart_server(); !r) {
    return r;
  }
  for (std::size_t i = 1; i < commands.size(); ++i) {
    const auto& argv = commands[i];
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
