// The multi-process simulator on real SocketCAN: `amr sim --world-only` (wheel modules
// emulated on vcan0 / vcan1, lidar on /<robot>/scan), a real `amr-traffic-server` and one
// `amrd` per robot, each its own process, started from the launch files the simulator wrote,
// Fast DDS on the VM's loopback. The run is judged by metrics.json as the lockstep experiments
// are; then the robots stop cleanly (drives off) before the world goes.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "amr/traffic/traffic_config.hpp"
#include "server_ticket_log.hpp"
#include "world_only_fleet.hpp"

namespace amr::hil {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace std::chrono_literals;

class HilWorldOnly : public ::testing::TestWithParam<std::string> {};

TEST_P(HilWorldOnly, TwoAmrdProcessesRunTheScenarioOnVcanThroughTheTrafficServer) {
  const std::string scenario_name = GetParam();
  // A TCG VM (no KVM), two robots and their world on emulated CPUs: the control loop at
  // 50 Hz with a lenient TPDO miss limit and no mlockall, as test/hil/amrd; heartbeats every
  // 250 ms (a module is lost after 750 ms of silence, not 300), AMCL with fewer particles.
  // The guest's clock follows its instruction count (AMR_HIL_ICOUNT, set by ctest), so host
  // load slows the run but cannot make these deadlines pass.
  FleetOptions o;
  o.scenario = scenario_name;
  o.domain = 150;
  o.overlay_yaml =
      "control: {rate_hz: 50, tpdo_miss_limit: 50, lock_memory: false}\n"
      "can: {heartbeat_producer_ms: 250, heartbeat_consumer_ms: 1000}\n"
      "amcl: {min_particles: 100, max_particles: 500}\n";
  WorldOnlyFleet f(o);
  const auto t_start = std::chrono::steady_clock::now();
  ASSERT_TRUE(f.start());
  const double ready_s = seconds_since(t_start);
  // The run: the scenario's time limit (fleet_swap: 120 s) and some.
  ASSERT_TRUE(f.wait_run_finished(240s));
  const double run_s = seconds_since(t_start) - ready_s;
  const json m = f.metrics();
  ASSERT_FALSE(m.is_null()) << f.logs();
  std::printf("world-only %s: robots ready after %.1f s, run %.1f s (guest time); metrics: %s\n",
              scenario_name.c_str(), ready_s, run_s, m.dump().c_str());
  EXPECT_TRUE(m.at("completed").get<bool>()) << m.dump(2) << f.logs();
  EXPECT_FALSE(m.at("deadlock").get<bool>()) << m.dump(2);
  EXPECT_EQ(m.at("collisions").get<int>(), 0) << m.dump(2);
  EXPECT_GE(m.at("min_separation_m").get<double>(), 0.1) << m.dump(2);
  for (const auto& [id, r] : m.at("robots").items()) {
    EXPECT_TRUE(r.at("reached").get<bool>()) << id << "\n" << f.logs();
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
    const double window = traffic::load_traffic_config(f.out() / "launch" / "traffic.yaml")
                              .arbiter.contention_window_s;
    const std::string log = f.server_log();
    const auto t_a = first_request_s(log, "narrow", "amr_a");
    const auto t_b = first_request_s(log, "narrow", "amr_b");
    ASSERT_TRUE(t_a && t_b) << "no reserve of narrow by both robots in the server's log\n"
                            << f.logs();
    const json entries = m.at("regions").at("narrow").at("entries");
    const auto granted = grant_order(log, "narrow");
    // Always: robots enter in the order they were granted, each once (no double grant).
    EXPECT_EQ(entries, json(granted)) << m.dump(2) << f.logs();
    // 10 ms below the window: the log's stamp is taken just after the arbiter's own.
    const bool contended = *t_b - *t_a < window - 0.01;
    std::printf(
        "narrow_path: reserve of narrow at A %.3f s, B %.3f s (B - A = %.3f s, window %.2f s): "
        "%s; grants %s\n",
        *t_a, *t_b, *t_b - *t_a, window,
        contended ? "contended, priority decides" : "not contended, first come",
        json(granted).dump().c_str());
    if (contended) {
      EXPECT_EQ(entries, json::array({"amr_b", "amr_a"})) << m.dump(2) << f.logs();
    } else {
      EXPECT_EQ(entries.size(), 2U) << m.dump(2);
    }
  }
  EXPECT_GT(fs::file_size(f.out() / "final.png"), 1000U);
  f.shut_down();
}

// narrow_path: the corridor region through the real server's arbiter, B first; fleet_swap:
// the fleet layer fed by the server's /multi_robot relay.
INSTANTIATE_TEST_SUITE_P(Scenarios, HilWorldOnly, ::testing::Values("narrow_path", "fleet_swap"),
                         [](const auto& param_info) { return param_info.param; });

}  // namespace
}  // namespace amr::hil
