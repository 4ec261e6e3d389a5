#pragma once

#include <atomic>
#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string_view>
#include <thread>

#include "amr/config/costmap_config.hpp"
#include "amr/control/periodic_loop.hpp"
#include "amr/costmap/costmap_runner.hpp"
#include "amr/hal/realtime.hpp"
#include "amr/localization/laser_scan.hpp"
#include "amr/robot/robot_node.hpp"

namespace amr::robot {

/// One thread of a robot: name, rate and real-time request, all declared in kRobotThreads.
struct ThreadSpec {
  std::string_view name;
  double rate_hz;  ///< 0 = event driven (localization: per scan; costmap: per input)
  bool realtime;   ///< SCHED_FIFO + mlockall where permitted (control only)
};

/// The robot's threads (DESIGN.md "Threads and data flow on a robot"), in start order. The
/// control rate and its real-time priority come from robot.yaml `control:`.
inline constexpr ThreadSpec kRobotThreads[] = {
    {"control", 0.0, true},        // control.rate_hz (100 Hz default)
    {"localization", 0.0, false},  // per lidar scan; 10 Hz odometry-only when none comes
    {"costmap", 0.0, false},       // per new input, costmap.max_compose_rate_hz cap, tick
    {"planning", 10.0, false},     // inbox, mission, region client, A*, DWA, pose out
};

/// Runs a RobotNode's steps on their own threads, as amrd does: control in a PeriodicLoop
/// (SCHED_FIFO where permitted), localization woken by each new scan, planning at a fixed
/// rate, and the costmaps composed on new input: the node takes fleet poses, ticket replies
/// and masks on the comm listener threads (RobotNode::feed_from_listeners) and a
/// costmap::CostmapRunner per costmap composes as soon as a layer's input port signals,
/// rate-capped, with a tick for the sensor layers and fading poses. The local costmap (the
/// one the DWA reads) and the global one run on their own runners, so a large global
/// composition never delays a local snapshot. Hooks let the composition root do its own work
/// on the planning thread (apply goals before plan_cycle(), publish status after it) without
/// another thread.
class RobotThreads {
 public:
  struct Options {
    double control_rate_hz = 100.0;
    hal::RealtimeRequest control_realtime{};
    /// Compositions per second at most (token bucket, CostmapRunner) and without input.
    double compose_max_rate_hz = config::CostmapConfig{}.max_compose_rate_hz;
    double compose_tick_rate_hz = config::CostmapConfig{}.tick_rate_hz;
    /// The local costmap thread's SCHED_FIFO priority where permitted (0 = SCHED_OTHER); amrd
    /// takes costmap.rt_priority, which the config keeps below control's.
    int costmap_rt_priority = 0;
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
  /// Joins planning, detaches the listener feed (inputs queue in the inbox again), joins the
  /// costmap runners and localization; control keeps running (the wheels are held by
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

  /// The local costmap's runner (null before start()): its published() signal says when a
  /// new snapshot is out (amrd --costmap-probe).
  const costmap::CostmapRunner* local_costmap_runner() const noexcept {
    return local_costmap_.get();
  }

  /// What the system refused for the control thread ("" when all was granted).
  const std::string& realtime_refused() const noexcept;
  /// What the system refused for the local costmap thread ("" when granted or not asked);
  /// final once both runners run (start() waits for that).
  std::string costmap_realtime_refused() const;
  control::LoopTimingStats control_stats() const noexcept;

 private:
  void localization_loop();

  RobotNode& node_;
  Options options_;
  core::SteadyClock clock_;
  std::unique_ptr<control::PeriodicLoop> control_;
  std::unique_ptr<costmap::CostmapRunner> local_costmap_;
  std::unique_ptr<costmap::CostmapRunner> global_costmap_;
  mutable std::mutex costmap_rt_mutex_;  // the runners' start hooks vs the reader; once each
  std::condition_variable costmap_rt_done_;
  int costmap_threads_started_ = 0;
  std::string costmap_rt_refused_;
  std::unique_ptr<control::PeriodicLoop> planning_;
  std::thread localization_;
  std::mutex scan_mutex_;  // post_scan() vs the localization thread only
  std::condition_variable scan_ready_;
  std::optional<localization::LaserScan> pending_scan_;
  bool stop_localization_ = false;
  std::atomic<std::uint64_t> scans_processed_{0};
};

}  // namespace amr::robot
