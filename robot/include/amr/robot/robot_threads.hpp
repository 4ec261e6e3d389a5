#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string_view>
#include <thread>

#include "amr/control/periodic_loop.hpp"
#include "amr/hal/realtime.hpp"
#include "amr/localization/laser_scan.hpp"
#include "amr/robot/robot_node.hpp"

namespace amr::robot {

/// One thread of a robot: name, rate and real-time request, all declared in kRobotThreads.
struct ThreadSpec {
  std::string_view name;
  double rate_hz;  ///< 0 = event driven (localization: per scan)
  bool realtime;   ///< SCHED_FIFO + mlockall where permitted (control only)
};

/// The robot's threads (DESIGN.md "Threads and data flow on a robot"), in start order. The
/// control rate and its real-time priority come from robot.yaml `control:`.
inline constexpr ThreadSpec kRobotThreads[] = {
    {"control", 0.0, true},        // control.rate_hz (100 Hz default)
    {"localization", 0.0, false},  // per lidar scan; 10 Hz odometry-only when none comes
    {"costmap", 20.0, false},      // compose, rate-capped by costmap.max_compose_rate_hz
    {"planning", 10.0, false},     // inbox, mission, region client, A*, DWA, pose out
};

/// Runs a RobotNode's steps on their own threads, as amrd does: control in a PeriodicLoop
/// (SCHED_FIFO where permitted), localization woken by each new scan, costmap and planning at
/// fixed rates. Hooks let the composition root do its own work on the planning thread (apply
/// goals before plan_cycle(), publish status after it) without another thread.
class RobotThreads {
 public:
  struct Options {
    double control_rate_hz = 100.0;
    hal::RealtimeRequest control_realtime{};
    double costmap_rate_hz = kRobotThreads[2].rate_hz;
    double planning_rate_hz = kRobotThreads[3].rate_hz;
    /// Planning thread, before / after each plan_cycle().
    std::function<void(core::Nanoseconds now)> before_plan;
    std::function<void(core::Nanoseconds now)> after_plan;
  };

  RobotThreads(RobotNode& node, Options options);
  ~RobotThreads();
  RobotThreads(const RobotThreads&) = delete;
  RobotThreads& operator=(const RobotThreads&) = delete;

  /// Starts control, then localization, costmap and planning. The wheel modules must be booted.
  void start();
  /// Joins planning, costmap and localization; control keeps running (the wheels are held by
  /// it until stop_control()). After this the caller owns the planning-thread state
  /// (RobotNode::shutdown() may be called).
  void stop_planning();
  /// Joins the control thread. After this the caller owns the wheel-module driver.
  void stop_control();

  /// Any thread (a Fast DDS listener): the newest scan, taken by the localization thread.
  /// Scans that arrive while one is waiting replace it.
  void post_scan(const localization::LaserScan& scan);
  std::uint64_t scans_processed() const noexcept {
    return scans_processed_.load(std::memory_order_acquire);
  }

  /// What the system refused for the control thread ("" when all was granted).
  const std::string& realtime_refused() const noexcept;
  control::LoopTimingStats control_stats() const noexcept;

 private:
  void localization_loop();

  RobotNode& node_;
  Options options_;
  core::SteadyClock clock_;
  std::unique_ptr<control::PeriodicLoop> control_;
  std::unique_ptr<control::PeriodicLoop> costmap_;
  std::unique_ptr<control::PeriodicLoop> planning_;
  std::thread localization_;
  std::mutex scan_mutex_;  // post_scan() vs the localization thread only
  std::condition_variable scan_ready_;
  std::optional<localization::LaserScan> pending_scan_;
  bool stop_localization_ = false;
  std::atomic<std::uint64_t> scans_processed_{0};
};

}  // namespace amr::robot
