#include "robot_daemon.hpp"

#include <atomic>
#include <cmath>
#include <ctime>
#include <iostream>
#include <optional>
#include <thread>

#include "amr/comm/dds_ports.hpp"
#include "amr/comm/robot_ops.hpp"
#include "amr/comm/wire_health.hpp"
#include "amr/config/config_error.hpp"
#include "amr/firmware_if/emulator/virtual_wheel_rig.hpp"
#include "amr/hal/socket_can_bus.hpp"
#include "amr/planning/dwa_params_watcher.hpp"
#include "amr/robot/operator_feed.hpp"
#include "amr/robot/operator_link.hpp"
#include "amr/robot/robot_threads.hpp"
#include "amr/robot/ros2_feed.hpp"
#include "costmap_probe.hpp"
#include "daemon_log.hpp"
#include "shutdown.hpp"

namespace amr::tools {
namespace {

using namespace std::chrono_literals;

std::int64_t clock_ns(clockid_t id) {
  timespec ts{};
  ::clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

int fail(const std::string& what) {
  std::cerr << "amrd: " << what << "\n";
  return 1;
}

/// The planning thread's operator work: goals in before plan_cycle(), status out after it.
class OperatorDesk {
 public:
  OperatorDesk(robot::RobotNode& node, robot::RobotInbox& inbox, robot::GoalIntake& goals,
               comm::DaemonPort& port, std::int64_t wall_offset_ns, const config::Ros2Config& ros2)
      : node_(node),
        inbox_(inbox),
        goals_(goals),
        port_(port),
        feed_(port),
        wall_offset_ns_(wall_offset_ns) {
    if (port.ros2_face()) {
      ros2_.emplace(ros2);
    }
  }

  void before_plan(core::Nanoseconds /*now*/) {
    if (!goals_.pending()) {
      return;
    }
    const auto map = inbox_.latest_map();  // a copy, taken only when a goal waits
    for (const auto& d : goals_.apply(node_, map->grid)) {
      if (d.accepted) {
        daemon_log("goal %llu accepted: (%.3f, %.3f, %.3f)", static_cast<unsigned long long>(d.seq),
                   d.goal.x, d.goal.y, d.goal.yaw);
      } else {
        daemon_log("goal %llu rejected: %s", static_cast<unsigned long long>(d.seq),
                   d.reason.c_str());
      }
      last_goal_ = d;
    }
  }

  void after_plan(core::Nanoseconds now) {
    const robot::RobotStatus s = node_.status();
    comm::RobotStatusSample sample = robot::make_status(node_.id(), s, node_.control_outputs(),
                                                        last_goal_, now.count() + wall_offset_ns_);
    sample.malformed = comm::malformed_summary(comm::wire_health());
    std::string problem;
    if (auto before = feed_.send_status(std::move(sample), now, problem)) {
      log_transitions(*before, *feed_.published());
    }
    feed_.send_plan(node_.id(), node_.plan(), now, now.count() + wall_offset_ns_, problem);
    if (!problem.empty()) {
      daemon_log("%s", problem.c_str());
    }
    if (ros2_) {
      publish_ros2(now);
    }
  }

 private:
  static void log_transitions(const comm::RobotStatusSample& was,
                              const comm::RobotStatusSample& is) {
    if (was.state != is.state) {
      // "stopped" is the control loop refusing to drive: the operator needs its reason.
      const std::string why =
          is.state == "stopped" ? " [" + is.safety + ": " + is.stop_reason + "]" : "";
      daemon_log("state %s%s%s%s (%.2f, %.2f)", is.state.c_str(),
                 is.waiting_for.empty() ? "" : " for ", is.waiting_for.c_str(), why.c_str(),
                 is.pose.x, is.pose.y);
    }
    if (is.mission_done && !was.mission_done && is.steps > 0) {
      daemon_log(is.failed_steps > was.failed_steps ? "goal failed at (%.2f, %.2f): %s"
                                                    : "goal reached at (%.2f, %.2f)%s",
                 is.pose.x, is.pose.y,
                 is.failed_steps > was.failed_steps ? is.last_problem.c_str() : "");
    }
    if (is.faults != was.faults) {
      daemon_log("faults: %s", is.faults.empty() ? "none" : is.faults.c_str());
    }
    if (is.last_problem != was.last_problem && !is.last_problem.empty()) {
      daemon_log("problem: %s", is.last_problem.c_str());
    }
  }

  /// The ROS 2 face's outputs (amcl_pose, odom, /tf, costmaps) and the initial pose's fate.
  void publish_ros2(core::Nanoseconds now) {
    if (auto done = ros2_->initial_pose_outcome(node_)) {
      if (done->accepted) {
        daemon_log("initialpose %llu: AMCL re-initialised at (%.3f, %.3f, %.3f)",
                   static_cast<unsigned long long>(done->seq), done->pose.x, done->pose.y,
                   done->pose.yaw);
      } else {
        daemon_log("initialpose %llu: AMCL refused its covariance, estimate unchanged",
                   static_cast<unsigned long long>(done->seq));
      }
    }
    std::string problem = ros2_->publish(node_, port_, now);
    // A failing write repeats every cycle: log a change only.
    if (problem != ros2_problem_ && !problem.empty()) {
      daemon_log("ROS 2 face: %s", problem.c_str());
    }
    ros2_problem_ = std::move(problem);
  }

  robot::RobotNode& node_;
  robot::RobotInbox& inbox_;
  robot::GoalIntake& goals_;
  comm::DaemonPort& port_;
  robot::OperatorFeed feed_;
  std::optional<robot::Ros2Feed> ros2_;  ///< comm.ros2.enabled only
  std::string ros2_problem_;
  std::int64_t wall_offset_ns_;
  std::optional<robot::GoalDecision> last_goal_;
};

}  // namespace

int run_robot_daemon(const DaemonOptions& o, const std::atomic<bool>& stop,
                     std::atomic<bool>& reload) {
  const config::RobotConfig& cfg = o.config;
  core::SteadyClock clock;
  // Declared before the ports: their listener threads write here until the ports are gone.
  robot::RobotInbox inbox;
  robot::GoalIntake goals;
  const std::int64_t wall_offset_ns = clock_ns(CLOCK_REALTIME) - clock_ns(CLOCK_MONOTONIC);

  // Wheel modules: SocketCAN, or both emulated on an in-process bus.
  std::unique_ptr<firmware_if::emulator::VirtualWheelRig> rig;
  std::unique_ptr<hal::SocketCanBus> socket_bus;
  hal::CanBus* bus = nullptr;
  if (o.can == "virtual") {
    rig = std::make_unique<firmware_if::emulator::VirtualWheelRig>(cfg.can, cfg.wheels, clock);
    rig->start();
    bus = &rig->master_port();
  } else {
    auto opened = hal::SocketCanBus::open(o.can);
    if (!opened) {
      return fail("--can " + o.can + ": " + opened.error().message);
    }
    socket_bus = std::move(*opened);
    bus = socket_bus.get();
  }

  // DDS: the traffic-server side (RobotPort) and the operator side (DaemonPort).
  auto robot_port = comm::make_dds_robot_port(cfg.comm, o.robot_id);
  if (!robot_port) {
    return fail("DDS: " + robot_port.error().message);
  }
  if (auto s = (*robot_port)->start(inbox.handlers()); !s) {
    return fail("DDS: " + s.error().message);
  }
  auto daemon_port = comm::make_dds_daemon_port(cfg.comm, o.robot_id);
  if (!daemon_port) {
    return fail("DDS: " + daemon_port.error().message);
  }
  std::string lidar = "none";
  if (o.lidar == LidarSource::topic) {
    lidar = comm::ros_name(comm::Topic::scan, o.robot_id);
    if (cfg.comm.ros2.enabled) {  // our own scan moved; the ROS 2 one took its name
      lidar = std::string(comm::kMovedOwnTopicPrefix);
      lidar.append(comm::ros_name(comm::Topic::scan, o.robot_id));
      lidar.append(" and ");
      lidar.append(comm::ros_name(
          comm::Topic::ros_scan,
          comm::namespace_path(config::expand_robot(cfg.comm.ros2.ros_namespace, o.robot_id))));
    }
  }
  daemon_log("%s: domain %d, transport %s, CAN %s, lidar %s%s; waiting for /map",
             o.robot_id.c_str(), cfg.comm.domain_id, cfg.comm.transport.c_str(), o.can.c_str(),
             lidar.c_str(), cfg.comm.ros2.enabled ? ", ROS 2 face on" : "");
  const auto map_deadline = std::chrono::steady_clock::now() + core::from_seconds(o.map_timeout_s);
  std::optional<comm::Grid8Sample> map;
  while (!(map = inbox.latest_map())) {
    if (stop.load()) {
      daemon_log("stopped before /map arrived");
      return 0;
    }
    if (std::chrono::steady_clock::now() > map_deadline) {
      std::string why = "no /map from the traffic server within ";
      why.append(std::to_string(o.map_timeout_s))
          .append(" s (domain ")
          .append(std::to_string(cfg.comm.domain_id))
          .append(", transport ")
          .append(cfg.comm.transport)
          .append(")");
      // The face moves our map to /amr/map: a server and a robot that disagree on it never meet.
      why.append(cfg.comm.ros2.enabled
                     ? "; comm.ros2 is on, so the map is read from /amr/map: the traffic server "
                       "needs comm.ros2.enabled too"
                     : "; if the traffic server has comm.ros2 on, this robot needs it too");
      return fail(why);
    }
    std::this_thread::sleep_for(20ms);
  }

  firmware_if::DriverConfig dc = firmware_if::DriverConfig::from_config(cfg.can);
  dc.tpdo_deadline = core::from_seconds(0.4 / cfg.control.rate_hz);
  firmware_if::WheelModuleDriver driver(*bus, clock, dc);
  if (auto st = driver.boot(); !st) {
    return fail("wheel modules on " + o.can + " did not boot: " + st.error().message);
  }

  robot::RobotNodeOptions ro;
  ro.robot_id = o.robot_id;
  ro.priority = o.priority;
  ro.config = cfg;
  ro.layers = cfg.costmap.layers;
  ro.initial_pose = o.initial_pose;
  // A restart must count as a new session for the arbiter: the wall clock increases.
  ro.session = static_cast<std::uint64_t>(clock_ns(CLOCK_REALTIME) / 1'000'000);
  ro.stamp_offset_ns = wall_offset_ns;
  robot::RobotNode node(std::move(ro), driver, **robot_port, inbox, *map);
  // --dwa: the planner takes each valid edit at its next cycle (lock-free); a bad edit is
  // logged and the running set stays.
  std::unique_ptr<planning::DwaParamsWatcher> dwa;
  if (o.dwa_file) {
    try {
      dwa = std::make_unique<planning::DwaParamsWatcher>(*o.dwa_file);
    } catch (const config::ConfigError& e) {
      return fail(std::string("--dwa: ") + e.what());
    }
    dwa->set_listener([file = o.dwa_file->string()](const planning::DwaReloadReport& r) {
      if (r.ok) {
        daemon_log("dwa: %s reloaded (set %llu)", file.c_str(),
                   static_cast<unsigned long long>(r.version));
      } else {
        daemon_log("dwa: %s rejected, set %llu stays: %s", file.c_str(),
                   static_cast<unsigned long long>(r.version), r.message.c_str());
      }
    });
    node.set_dwa_source(dwa.get());
    dwa->start(500ms);
  }

  OperatorDesk desk(node, inbox, goals, **daemon_port, wall_offset_ns, cfg.comm.ros2);
  robot::RobotThreads::Options to;
  to.control_rate_hz = cfg.control.rate_hz;
  to.compose_max_rate_hz = cfg.costmap.max_compose_rate_hz;
  to.compose_tick_rate_hz = cfg.costmap.tick_rate_hz;
  to.costmap_rt_priority = cfg.costmap.rt_priority;
  to.control_realtime = {cfg.control.rt_priority, cfg.control.cpu_affinity,
                         cfg.control.lock_memory};
  to.before_plan = [&desk](core::Nanoseconds now) { desk.before_plan(now); };
  to.after_plan = [&desk](core::Nanoseconds now) { desk.after_plan(now); };
  robot::RobotThreads threads(node, std::move(to));

  comm::DaemonHandlers h;
  h.on_goal = [&goals](const comm::GoalSample& g) { goals.post(g); };
  h.on_bad_goal = [&goals](std::uint64_t seq, const std::string& reason) {
    goals.post_rejected(seq, reason);
  };
  h.on_scan = [&threads](const comm::ScanSample& s) {
    localization::LaserScan scan;
    robot::to_laser_scan(s, scan);
    threads.post_scan(scan);
  };
  // A pose off the map would move the costmap windows and AMCL's particles there; goals are
  // checked against the map the same way. Logged like rejections: a flood stays a few lines.
  std::atomic<std::uint64_t> initial_poses{0};
  h.on_initial_pose = [&node, &initial_poses, geometry = map->grid.geometry()](
                          const core::Pose2& pose, const comm::PlanarCovariance& cov) {
    const std::uint64_t n = initial_poses.fetch_add(1) + 1;
    const bool log = n <= 10 || n % 100 == 0;
    if (!geometry.world_to_cell({pose.x, pose.y})) {
      if (log) {
        daemon_log("initialpose refused: (%.3f, %.3f) is outside the map", pose.x, pose.y);
      }
      return;
    }
    const std::uint64_t seq = node.request_initial_pose(pose, cov);
    if (log) {
      daemon_log("initialpose %llu: (%.3f, %.3f, %.3f), sigma xy %.3f m, yaw %.3f rad",
                 static_cast<unsigned long long>(seq), pose.x, pose.y, pose.yaw,
                 std::sqrt(0.5 * (cov[0] + cov[4])), std::sqrt(cov[8]));
    }
  };
  // A broken sensor would send a bad scan 10 times a second: the first few and every 100th.
  std::atomic<std::uint64_t> dropped{0};
  h.on_rejected = [&dropped](const comm::Rejection& r) {
    const std::uint64_t n = dropped.fetch_add(1) + 1;
    if (n <= 3 || n % 100 == 0) {
      daemon_log("dropped a message on %s: %s (%llu so far)",
                 comm::ros_name(r.topic, "<robot>").c_str(), r.reason.c_str(),
                 static_cast<unsigned long long>(n));
    }
  };
  threads.start();
  if (!threads.realtime_refused().empty()) {
    daemon_log("control thread: %s", threads.realtime_refused().c_str());
  }
  if (const std::string refused = threads.costmap_realtime_refused(); !refused.empty()) {
    daemon_log("costmap thread: %s", refused.c_str());
  }
  std::unique_ptr<CostmapProbe> probe;
  if (!o.costmap_probe.empty()) {
    probe = std::make_unique<CostmapProbe>(
        node.local_costmap(), threads.local_costmap_runner()->published(), o.costmap_probe);
    probe->start();
  }
  if (auto s = (*daemon_port)->start(std::move(h), o.lidar == LidarSource::topic); !s) {
    daemon_port->reset();
    threads.stop_planning();
    (void)stop_wheels(node, threads, driver, clock, 1000ms);
    return fail("DDS: " + s.error().message);
  }
  daemon_log("ready: wheel modules booted, %zu x %zu map, at (%.2f, %.2f, %.2f)",
             static_cast<std::size_t>(map->grid.width()),
             static_cast<std::size_t>(map->grid.height()), o.initial_pose.x, o.initial_pose.y,
             o.initial_pose.yaw);

  while (!stop.load()) {
    if (reload.exchange(false)) {
      if (dwa) {
        dwa->request_reload();
      } else {
        daemon_log("SIGHUP: nothing to reload (no --dwa file)");
      }
    }
    std::this_thread::sleep_for(20ms);
  }
  if (dwa) {
    dwa->stop();
  }

  daemon_log("shutdown: stopping");
  if (probe) {
    probe->stop();
  }
  threads.stop_planning();
  daemon_port->reset();  // after the planning thread (it publishes status), before `threads`
  const auto unconfirmed = release_regions(node, inbox, clock, 2000ms);
  const bool off = stop_wheels(node, threads, driver, clock, 2000ms);
  if (rig) {
    daemon_log("shutdown: emulated modules: %s", firmware_if::emulator::describe(*rig).c_str());
    rig->stop();
  }
  if (const auto dropped_wire = comm::malformed_summary(comm::wire_health());
      !dropped_wire.empty()) {
    daemon_log("shutdown: undecodable samples dropped: %s", dropped_wire.c_str());
  }
  const auto stats = threads.control_stats();
  daemon_log("shutdown: done (control loop %llu cycles, %llu overruns)",
             static_cast<unsigned long long>(stats.cycles),
             static_cast<unsigned long long>(stats.overruns));
  // An unconfirmed release (no server) is logged, not a failure: the server frees a lost
  // robot's regions itself. Drives that did not switch off are.
  (void)unconfirmed;
  return off ? 0 : 1;
}

}  // namespace amr::tools
