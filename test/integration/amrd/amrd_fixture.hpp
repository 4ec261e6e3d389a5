#pragma once
// The amrd test fixture: a gate room, a traffic server and amrd as child processes over real
// Fast DDS (domains 140-159), shared by test_amrd.cpp and test_amrd_ros2.cpp (one binary).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <fstream>
#include <mutex>
#include <optional>
#include <thread>

#include "amr/comm/participant.hpp"
#include "amr/comm/robot_ops.hpp"
#include "amr/comm/typed_pubsub.hpp"
#include "amr/msg/amr_msgsPubSubTypes.h"
#include "amr/msg/ros2_msgsPubSubTypes.h"
#include "amr/test_support/gate_room.hpp"
#include "amr/test_support/netns.hpp"
#include "amr/test_support/run_command.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "amr/traffic/control_channel.hpp"
#include "child_process.hpp"
#include "server_process.hpp"

namespace amr {

using namespace std::chrono_literals;
using test::ChildProcess;

inline int unique_domain_id() {
  static int counter = 0;
  return 140 + (static_cast<int>(::getpid()) * 7 + counter++) % 20;
}

/// A 10 m x 3 m room (walls on the border cells), region "gate" across it at x in [4, 6].
class AmrdFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = unique_domain_id();
    test_support::write_gate_room(dir_);
    socket_ = (dir_.path() / "ctl.sock").string();
    dir_.write("traffic.yaml", "comm: {domain_id: " + std::to_string(domain_) +
                                   "}\nmap: room.yaml\nregions: regions.yaml\n"
                                   "control_socket: ctl.sock\nrelay_rate_hz: 10\n");
    // Sanitizer builds reserve terabytes of address space: no mlockall; no SCHED_FIFO here.
    // The test machine is shared and the emulated modules run unprivileged next to the
    // sanitized loop: 50 Hz with a lenient TPDO miss limit keeps a busy moment from faulting.
    dir_.write("robot.yaml",
               "control: {lock_memory: false, rate_hz: 50, tpdo_miss_limit: 25}\n"
               "costmap: {layers: [static, obstacle, inflation, region]}\n"
               "amcl: {min_particles: 100, max_particles: 300}\n");
  }

  std::unique_ptr<ChildProcess> start_server() {
    return test::start_traffic_server(AMR_TRAFFIC_SERVER, dir_.path() / "traffic.yaml", socket_,
                                      15s);
  }

  std::vector<std::string> amrd_argv(const std::string& lidar = "none") const {
    return {AMR_AMRD,
            "--config",
            (dir_.path() / "robot.yaml").string(),
            "--robot",
            "amr_a",
            "--can",
            "virtual",
            "--lidar",
            lidar,
            "--pose",
            "1,1.5,0",
            "--domain",
            std::to_string(domain_),
            "--rt-priority",
            "0"};
  }

  std::unique_ptr<ChildProcess> start_amrd(const std::string& lidar = "none") {
    auto amrd = std::make_unique<ChildProcess>(amrd_argv(lidar), true);
    EXPECT_TRUE(amrd->wait_line("amrd: ready", 40s, true)) << joined(*amrd);
    return amrd;
  }

  /// `amr ctl ARGS` with this test's domain; its output, `status` its exit status.
  std::string ctl(const std::string& args, int& status) const {
    return test_support::run_command(
        std::string(AMR_TOOL) + " ctl --domain " + std::to_string(domain_) + " " + args + " 2>&1",
        status);
  }
  std::string server_status() const { return test::control_status(socket_); }
  bool server_status_eventually(const std::string& needle, std::chrono::milliseconds timeout) {
    return test::control_status_eventually(socket_, needle, timeout);
  }
  bool robots_eventually(const std::string& needle, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      int st = 0;
      if (ctl("robots amr_a --timeout-s 2", st).find(needle) != std::string::npos) {
        return true;
      }
      std::this_thread::sleep_for(200ms);
    }
    return false;
  }
  static std::string joined(const ChildProcess& p) {
    std::string out;
    for (const auto& l : p.lines()) {
      out += l + "\n";
    }
    return out;
  }
  static bool has_line_containing(const ChildProcess& p, const std::string& needle) {
    for (const auto& l : p.lines()) {
      if (l.find(needle) != std::string::npos) {
        return true;
      }
    }
    return false;
  }

  int domain_ = 0;
  test_support::TempDir dir_;
  std::string socket_;
};

}  // namespace amr
