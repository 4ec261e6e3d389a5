#include "amr/robot/robot_threads.hpp"

#include <tuple>

namespace amr::robot {

RobotThreads::RobotThreads(RobotNode& node, Options options)
    : node_(node), options_(std::move(options)) {}

RobotThreads::~RobotThreads() {
  stop_planning();
  stop_control();
}

void RobotThreads::start() {
  control::PeriodicLoop::Options c;
  c.name = std::string(kRobotThreads[0].name);
  c.rate_hz = options_.control_rate_hz;
  c.realtime = options_.control_realtime;
  c.publish_every = std::max(1, static_cast<int>(options_.control_rate_hz / 10.0));
  control_ = std::make_unique<control::PeriodicLoop>(
      c, [this](core::Nanoseconds now) { node_.control_cycle(now); });
  control_->start();

  stop_localization_ = false;
  localization_ = std::thread([this] { localization_loop(); });

  local_costmap_ = std::make_unique<costmap::CostmapRunner>(
      node_.local_costmap(), clock_, options_.compose_max_rate_hz, options_.compose_tick_rate_hz);
  global_costmap_ = std::make_unique<costmap::CostmapRunner>(
      node_.global_costmap(), clock_, options_.compose_max_rate_hz, options_.compose_tick_rate_hz);
  // Only the local costmap (the DWA's) gets the real-time priority: a global composition
  // covers the whole map (a re-inflation of a large map takes long) and at SCHED_FIFO it
  // would hold a core against the planning and comm threads.
  for (auto [runner, name, realtime] :
       {std::tuple{local_costmap_.get(), "costmap", true},
        std::tuple{global_costmap_.get(), "costmap-global", false}}) {
    runner->on_thread_start([this, thread_name = std::string(name), realtime] {
      hal::set_thread_name(thread_name);
      std::string refused;
      if (realtime && options_.costmap_rt_priority > 0) {
        refused = hal::apply_realtime({options_.costmap_rt_priority, -1, false}).refused;
      }
      {
        const std::lock_guard lock(costmap_rt_mutex_);
        if (!refused.empty() && costmap_rt_refused_.empty()) {
          costmap_rt_refused_ = thread_name + ": " + refused;
        }
        ++costmap_threads_started_;
      }
      costmap_rt_done_.notify_all();
    });
    runner->start();
  }
  {
    std::unique_lock lock(costmap_rt_mutex_);
    costmap_rt_done_.wait(lock, [this] { return costmap_threads_started_ == 2; });
  }
  // From here the listeners write the fleet, region (grants) and mask layers' input ports,
  // which wake the runners: no wait for the planning thread's drain.
  node_.feed_from_listeners(&clock_);

  control::PeriodicLoop::Options p;
  p.name = std::string(kRobotThreads[3].name);
  p.rate_hz = options_.planning_rate_hz;
  planning_ = std::make_unique<control::PeriodicLoop>(p, [this](core::Nanoseconds now) {
    if (options_.before_plan) {
      options_.before_plan(now);
    }
    node_.plan_cycle(now);
    if (options_.after_plan) {
      options_.after_plan(now);
    }
  });
  planning_->start();
}

void RobotThreads::stop_planning() {
  if (planning_) {
    planning_->stop();
  }
  // Before the caller takes over the planning-thread state (shutdown, the region client).
  node_.feed_from_listeners(nullptr);
  for (auto* runner : {local_costmap_.get(), global_costmap_.get()}) {
    if (runner != nullptr) {
      runner->stop();
    }
  }
  {
    const std::lock_guard lock(scan_mutex_);
    stop_localization_ = true;
  }
  scan_ready_.notify_all();
  if (localization_.joinable()) {
    localization_.join();
  }
}

void RobotThreads::stop_control() {
  if (control_) {
    control_->stop();
  }
}

void RobotThreads::post_scan(const localization::LaserScan& scan) {
  {
    const std::lock_guard lock(scan_mutex_);
    pending_scan_ = scan;
  }
  scan_ready_.notify_one();
}

void RobotThreads::localization_loop() {
  localization::LaserScan scan;
  // Without a scan for this long the costmaps still follow the robot on odometry.
  const auto no_scan_period = std::chrono::milliseconds(100);
  for (;;) {
    {
      std::unique_lock lock(scan_mutex_);
      const bool got = scan_ready_.wait_for(
          lock, no_scan_period, [this] { return stop_localization_ || pending_scan_.has_value(); });
      if (stop_localization_) {
        return;
      }
      if (!got) {
        lock.unlock();
        node_.on_no_scan(clock_.now());
        continue;
      }
      scan = std::move(*pending_scan_);
      pending_scan_.reset();
    }
    node_.on_scan(scan, clock_.now());
    scans_processed_.fetch_add(1, std::memory_order_acq_rel);
  }
}

const std::string& RobotThreads::realtime_refused() const noexcept {
  static const std::string kNotStarted;
  return control_ ? control_->realtime_refused() : kNotStarted;
}

std::string RobotThreads::costmap_realtime_refused() const {
  const std::lock_guard lock(costmap_rt_mutex_);
  return costmap_rt_refused_;
}

control::LoopTimingStats RobotThreads::control_stats() const noexcept {
  return control_ ? control_->stats() : control::LoopTimingStats{};
}

}  // namespace amr::robot
