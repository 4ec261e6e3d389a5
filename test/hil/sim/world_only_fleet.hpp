#pragma once
// A multi-process fleet for HIL tests: `amr sim --world-only` (the world, wheel modules on
// vcan), a real `amr-traffic-server` (with --log-tickets) and one `amrd` per robot, each its
// own process, started from the launch files the simulator writes. Used by the real-time
// scenario tests and by the fault campaign, which kill, restart and disturb these processes.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "amr/core/region.hpp"
#include "amr/test_support/child_process.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace amr::hil {

using Process = test_support::ChildProcess;

/// Polls `pred` every 50 ms until it holds or `timeout` (guest time) has passed.
bool wait_until(const std::function<bool()>& pred, std::chrono::milliseconds timeout);
double seconds_since(std::chrono::steady_clock::time_point t);

struct FleetOptions {
  std::string scenario;  ///< name under config/scenarios
  int domain = 150;
  std::string overlay_yaml;  ///< merged over each robot's robot.yaml (--robot-overlay)
  bool journal = false;      ///< the server keeps an arbiter journal (DIR/arbiter.journal)
};

/// One robot's line in the server's `amr ctl status`.
struct StatusRobot {
  core::Vec2 position;
  bool alive = false;
};

class WorldOnlyFleet {
 public:
  explicit WorldOnlyFleet(FleetOptions options);
  /// The world, then the server, then the robots; returns once every amrd is ready.
  ::testing::AssertionResult start();
  /// Waits for the simulator's "run finished" (every plan done, or the time limit).
  ::testing::AssertionResult wait_run_finished(std::chrono::seconds timeout);
  nlohmann::json metrics() const;
  /// SIGTERM to the robots still running (each must stop its wheels and exit 0), then the
  /// world, then the server; failures are reported as test failures.
  void shut_down();

  Process& sim() { return *sim_; }
  Process& server() { return *server_; }
  Process& robot(std::size_t i) { return *robots_.at(i); }
  std::size_t robot_count() const { return robots_.size(); }
  const std::vector<std::string>& robot_ids() const { return robot_ids_; }
  /// The robot's wheel bus (amrd --can), e.g. "vcan1".
  const std::string& robot_can(std::size_t i) const { return robot_can_.at(i); }
  std::size_t robot_index(const std::string& id) const;
  /// SIGKILL, reaped; its output stays readable.
  void kill_robot(std::size_t i);
  void kill_server();
  /// Starts the server again with its first command line (same config, journal, socket).
  ::testing::AssertionResult restart_server();
  /// Everything every server incarnation logged, oldest first.
  std::string server_log() const;
  /// `amr ctl status` (or release etc.) on the server's control socket; nullopt if no reply.
  std::optional<std::string> control(const std::string& request) const;
  std::optional<StatusRobot> robot_status(const std::string& robot) const;
  /// The holder in `amr ctl status` ("" = free, nullopt = no reply).
  std::optional<std::string> holder(const std::string& region) const;
  const core::Region* region(const std::string& id) const;
  const std::filesystem::path& dir() const { return dir_.path(); }
  std::filesystem::path out() const { return dir_.path() / "out"; }
  /// All processes' output, for failure messages.
  std::string logs() const;

 private:
  FleetOptions options_;
  test_support::TempDir dir_;
  std::unique_ptr<Process> sim_;
  std::unique_ptr<Process> server_;
  std::vector<std::unique_ptr<Process>> robots_;
  std::vector<std::string> robot_ids_;
  std::vector<std::string> robot_can_;
  std::vector<std::string> server_argv_;
  std::string earlier_server_logs_;
  int server_runs_ = 0;
  std::string socket_;
  std::vector<core::Region> regions_;
};

}  // namespace amr::hil
