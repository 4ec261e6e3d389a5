// The multi-process simulator on real SocketCAN: `amr sim --world-only` (wheel modules
// emulated on vcan0 / vcan1, lidar on /<robot>/scan), a real `amr-traffic-server` and one
// `amrd` per robot, each its own process, started from the launch files the simulator wrote,
// Fast DDS on the VM's loopback. The run is judged by metrics.json as the lockstep experiments
// are; then the robots stop cleanly (drives off) before the world goes.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "amr/hal/socket_can_bus.hpp"
#include "amr/test_support/child_process.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "amr/traffic/control_channel.hpp"
#include "amr/traffic/traffic_config.hpp"
#include "server_ticket_log.hpp"

namespace amr {
namespace {

namespace fs = std::filesystem;
using Process = test_support::ChildProcess;
using nlohmann::json;
using namespace std::chrono_literals;

fs::path bin(const std::string& name) {
  return fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "bin" / name;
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

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

class HilWorldOnly : public ::testing::TestWithParam<std::string> {};

TEST_P(HilWorldOnly, TwoAmrdProcessesRunTheScenarioOnVcanThroughTheTrafficServer) {
  std::signal(SIGPIPE, SIG_IGN);
  for (const char* i : {"vcan0", "vcan1"}) {
    auto bus = hal::SocketCanBus::open(i);
    ASSERT_TRUE(bus.ok()) << i << " is not usable here (" << bus.error().message
                          << "); run this test through scripts/hil-vm, as ctest does";
  }
  const std::string scenario_name = GetParam();
  const fs::path scenario =
      test_support::source_dir() / "config" / "scenarios" / (scenario_name + ".yaml");
  test_support::TempDir dir;
  const fs::path out = dir.path() / "out";
  // A TCG VM (no KVM), sanitizer builds, two robots and their world on two emulated cores:
  // the control loop at 50 Hz with a lenient TPDO miss limit and no mlockall (ASan's shadow
  // memory), as test/hil/amrd; heartbeats every 250 ms (a module is lost after 750 ms of
  // silence, not 300: the guest stalls for that long under load, and a lost module stops the
  // robot for good); AMCL with fewer particles.
  const fs::path overlay =
      dir.write("vm_overlay.yaml",
                "control: {rate_hz: 50, tpdo_miss_limit: 50, lock_memory: false}\n"
                "can: {heartbeat_producer_ms: 250, heartbeat_consumer_ms: 1000}\n"
                "amcl: {min_particles: 100, max_particles: 500}\n");

  const auto t_start = std::chrono::steady_clock::now();
  Process sim({bin("amr").string(), "sim", "--world-only", "--scenario", scenario.string(), "--out",
               out.string(), "--domain", "150", "--robot-overlay", overlay.string(), "--hold",
               "--no-video", "--ready-timeout", "300"},
              dir.path() / "sim.log");
  ASSERT_TRUE(wait_until([&] { return contains(sim, "world up") || sim.wait_for(0ms) >= 0; }, 60s))
      << sim.output();
  ASSERT_TRUE(contains(sim, "world up")) << sim.output();
  const auto commands = command_lines(out / "launch" / "commands.txt");
  ASSERT_EQ(commands.size(), 3U) << sim.output();
  ASSERT_NE(commands[0][0].find("amr-traffic-server"), std::string::npos);

  // Every ticket in the server's log with the server's time: when the two requests reached
  // the arbiter decides what the region's order must be (below).
  auto server_argv = commands[0];
  server_argv.push_back("--log-tickets");
  Process server(server_argv, dir.path() / "server.log");
  const std::string socket = (out / "launch" / "traffic.sock").string();
  ASSERT_TRUE(
      wait_until([&] { return traffic::control_request(socket, "status", 200ms).ok(); }, 60s))
      << server.output();
  std::vector<std::unique_ptr<Process>> robots;
  for (std::size_t i = 1; i < commands.size(); ++i) {
    robots.push_back(
        std::make_unique<Process>(commands[i], dir.path() / ("amrd" + std::to_string(i) + ".log")));
  }
  for (auto& r : robots) {
    ASSERT_TRUE(wait_until([&] { return contains(*r, "amrd: ready"); }, 300s)) << r->output();
  }
  const double ready_s = seconds_since(t_start);
  const auto logs = [&] {
    const auto status = traffic::control_request(socket, "status", 2000ms);
    std::string all = "--- amr sim\n" + sim.output() + "\n--- server\n" + server.output() +
                      "\n--- amr ctl status\n" + (status ? *status : status.error().message);
    for (std::size_t i = 0; i < robots.size(); ++i) {
      all += "\n--- amrd " + std::to_string(i + 1) + "\n" + robots[i]->output();
    }
    return all;
  };
  // The run: the scenario's time limit (fleet_swap: 120 s) and some.
  ASSERT_TRUE(
      wait_until([&] { return contains(sim, "run finished") || sim.wait_for(0ms) >= 0; }, 240s))
      << logs();
  ASSERT_TRUE(contains(sim, "run finished")) << logs();
  const double run_s = seconds_since(t_start) - ready_s;

  std::ifstream in(out / "metrics.json");
  ASSERT_TRUE(in.good()) << sim.output();
  json m;
  in >> m;
  std::printf("world-only %s: robots ready after %.1f s, run %.1f s; metrics: %s\n",
              scenario_name.c_str(), ready_s, run_s, m.dump().c_str());
  EXPECT_TRUE(m.at("completed").get<bool>()) << m.dump(2) << logs();
  EXPECT_FALSE(m.at("deadlock").get<bool>()) << m.dump(2);
  EXPECT_EQ(m.at("collisions").get<int>(), 0) << m.dump(2);
  EXPECT_GE(m.at("min_separation_m").get<double>(), 0.1) << m.dump(2);
  for (const auto& [id, r] : m.at("robots").items()) {
    EXPECT_TRUE(r.at("reached").get<bool>()) << id << "\n" << logs();
    EXPECT_LT(r.at("loc_rmse_m").get<double>(), 0.1) << id << ": AMCL error";
    EXPECT_GT(r.at("path_length_m").get<double>(), 5.0) << id;
  }
  for (const auto& [region, r] : m.at("regions").items()) {
    EXPECT_LE(r.at("max_occupancy").get<int>(), 1) << region;
  }
  if (scenario_name == "narrow_path") {
    // The paper's experiment 4: B (priority 2) passes first. That holds only if B's request
    // reached the arbiter within the contention window after A's (or before it): a request
    // alone for a free region is granted once the window has passed, whatever its priority.
    // The window comes from the launch file the server read; both times from its ticket log.
    const double window =
        traffic::load_traffic_config(out / "launch" / "traffic.yaml").arbiter.contention_window_s;
    const auto t_a = hil::first_request_s(server.output(), "narrow", "amr_a");
    const auto t_b = hil::first_request_s(server.output(), "narrow", "amr_b");
    ASSERT_TRUE(t_a && t_b) << "no reserve of narrow by both robots in the server's log\n"
                            << logs();
    const json entries = m.at("regions").at("narrow").at("entries");
    const auto granted = hil::grant_order(server.output(), "narrow");
    // Always: robots enter in the order they were granted, each once (no double grant).
    EXPECT_EQ(entries, json(granted)) << m.dump(2) << logs();
    // 10 ms below the window: the log's stamp is taken just after the arbiter's own.
    const bool contended = *t_b - *t_a < window - 0.01;
    std::printf(
        "narrow_path: reserve of narrow at A %.3f s, B %.3f s (B - A = %.3f s, window %.2f s): "
        "%s; grants %s\n",
        *t_a, *t_b, *t_b - *t_a, window,
        contended ? "contended, priority decides" : "not contended, first come",
        json(granted).dump().c_str());
    if (contended) {
      EXPECT_EQ(entries, json::array({"amr_b", "amr_a"})) << m.dump(2) << logs();
    } else {
      EXPECT_EQ(entries.size(), 2U) << m.dump(2);
    }
  }
  EXPECT_GT(fs::file_size(out / "final.png"), 1000U);

  // The robots first (their wheels stop and the drives switch off on the emulated modules),
  // then the world, then the server.
  for (auto& r : robots) {
    r->signal(SIGTERM);
  }
  for (auto& r : robots) {
    EXPECT_EQ(r->wait_for(60s), 0) << r->output();
    EXPECT_TRUE(contains(*r, "shutdown: wheels stopped, drives disabled")) << r->output();
  }
  sim.signal(SIGTERM);
  EXPECT_EQ(sim.wait_for(30s), 0) << sim.output();
  server.signal(SIGINT);
  EXPECT_EQ(server.wait_for(20s), 0) << server.output();
}

// narrow_path: the corridor region through the real server's arbiter, B first; fleet_swap:
// the fleet layer fed by the server's /multi_robot relay.
INSTANTIATE_TEST_SUITE_P(Scenarios, HilWorldOnly, ::testing::Values("narrow_path", "fleet_swap"),
                         [](const auto& param_info) { return param_info.param; });

}  // namespace
}  // namespace amr
