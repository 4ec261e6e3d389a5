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
#include <utility>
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
  /// The network fault rows: the server runs in a network namespace of its own
  /// (kServerNetns), joined to the robots' (the test's) by a veth pair, kRobotAddress <->
  /// kServerAddress, and every process uses the `network` profile on its end of it; so
  /// robot <-> server traffic crosses the veth as UDP, where netem acts (on one host and in
  /// one namespace Fast DDS would carry it over shared memory). Robots and world talk among
  /// themselves as before (shared memory; multicast discovery loops back locally). Only in
  /// the HIL VM: it needs root, veth and netem.
  bool server_netns = false;
  /// With server_netns: a netem spec ("loss 10% delay 50ms") set on both ends of the veth
  /// before any process starts, for the whole run; "" none.
  std::string netem;
  /// Appended to every amrd command line (e.g. {"--map-timeout-s", "240"}).
  std::vector<std::string> amrd_args{};
};

inline constexpr const char* kServerNetns = "amr_srv";
inline constexpr const char* kRobotVeth = "amr_r";   ///< the robots' end
inline constexpr const char* kServerVeth = "amr_s";  ///< the server's end, in kServerNetns
inline constexpr const char* kRobotAddress = "10.77.0.1";
inline constexpr const char* kServerAddress = "10.77.0.2";

/// One true pose from the simulator's truth trace (amr sim --truth-trace).
struct TruthPose {
  std::chrono::steady_clock::time_point t;
  std::string robot;
  core::Vec2 position;
  double speed_m_s = 0.0;
};

/// One robot's line in the server's `amr ctl status`.
struct StatusRobot {
  core::Vec2 position;
  bool alive = false;
};

class WorldOnlyFleet {
 public:
  explicit WorldOnlyFleet(FleetOptions options);
  ~WorldOnlyFleet();
  WorldOnlyFleet(const WorldOnlyFleet&) = delete;
  WorldOnlyFleet& operator=(const WorldOnlyFleet&) = delete;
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
  /// Every true pose the simulator has written so far (10 ms steps, oldest first).
  std::vector<TruthPose> truth() const;
  /// With server_netns: `tc qdisc replace ... root netem SPEC` on both ends of the veth (each
  /// direction gets SPEC); an empty SPEC deletes the qdiscs (a clean link).
  ::testing::AssertionResult netem(const std::string& spec);
  /// With server_netns: `tc -s qdisc show` of both ends (packets sent and dropped).
  std::string netem_stats() const;
  /// Packets netem dropped and sent on both ends together, from netem_stats().
  std::pair<long, long> netem_dropped_sent() const;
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
  bool netns_made_ = false;
};

/// Runs argv to its end (30 s at most); its exit status (-1: still running) and output.
std::pair<int, std::string> run_command(const std::vector<std::string>& argv,
                                        const std::filesystem::path& log);

}  // namespace amr::hil
