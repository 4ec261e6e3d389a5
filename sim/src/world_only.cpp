#include "amr/sim/world_only.hpp"

#include <ctime>
#include <deque>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "amr/comm/robot_ops.hpp"
#include "amr/config/config_error.hpp"
#include "amr/robot/operator_link.hpp"
#include "amr/sim/goal_sequencer.hpp"
#include "amr/sim/lidar.hpp"
#include "amr/sim/run_pictures.hpp"
#include "amr/sim/vcan_robot.hpp"

namespace amr::sim {
namespace {

using namespace std::chrono_literals;
using SteadyTime = std::chrono::steady_clock::time_point;

std::int64_t realtime_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

double seconds_between(SteadyTime a, SteadyTime b) {
  return std::chrono::duration<double>(b - a).count();
}

std::string fixed(double v, int digits = 1) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(digits);
  o << v;
  return o.str();
}

/// The newest status and pose of one robot, written by Fast DDS listener threads.
struct Inbound {
  std::mutex mutex;
  std::optional<comm::RobotStatusSample> status;
  std::optional<comm::RobotPoseSample> pose;
  std::uint64_t poses = 0;
};

/// Real-time, below amrd's control thread (robot.yaml control.rt_priority, 80 by default): the
/// modules stand for microcontrollers of their own, which the robots' planning and
/// localization must not delay (without it a TCG VM running two robots missed 25 TPDO
/// deadlines in a row within 10 s); above the control loop they starved it there.
constexpr int kModuleRtPriority = 70;

struct TruthSample {
  std::int64_t stamp_ns = 0;  ///< CLOCK_REALTIME, as the robots stamp their poses
  core::Pose2 pose{};
};

/// [s] of true poses kept to score estimates against: more than a pose's trip from amrd's
/// planning thread through DDS takes even in an emulated VM.
constexpr std::int64_t kTruthHistoryNs = 3'000'000'000;

/// The recorded true pose nearest to `stamp_ns` (samples are 10 ms apart), none when the
/// stamp lies outside the history (a clock that jumped, or a pose from before the run).
std::optional<core::Pose2> truth_at(const std::deque<TruthSample>& history, std::int64_t stamp_ns) {
  if (history.empty() || stamp_ns < history.front().stamp_ns - 20'000'000 ||
      stamp_ns > history.back().stamp_ns + 20'000'000) {
    return std::nullopt;
  }
  const TruthSample* best = &history.front();
  for (const TruthSample& s : history) {
    if (std::llabs(s.stamp_ns - stamp_ns) < std::llabs(best->stamp_ns - stamp_ns)) {
      best = &s;
    }
  }
  return best->pose;
}

struct Robot {
  const ScenarioRobot* spec = nullptr;
  std::string interface;
  std::unique_ptr<VcanRobotBody> body;
  std::unique_ptr<SimLidar> lidar;
  localization::LaserScan scan;
  comm::ScanSample wire;
  std::unique_ptr<Inbound> inbound = std::make_unique<Inbound>();
  std::unique_ptr<GoalSequencer> sequencer;
  std::deque<TruthSample> truth;
  std::uint64_t scored_poses = 0;
  bool scan_failed = false;
};

/// What stops a robot from starting, "" when it is ready for its first goal.
std::string not_ready(Robot& r, comm::OperatorPort& port) {
  std::optional<comm::RobotStatusSample> status;
  {
    // Never held across a call into Fast DDS: its listener threads take this mutex while
    // holding the participant's own locks (holding it into goal_readers() deadlocked the run).
    const std::lock_guard lock(r.inbound->mutex);
    status = r.inbound->status;
  }
  if (!status) {
    return "no status on /" + r.spec->id + "/status yet";
  }
  if (!status->localized) {
    return "not localized";
  }
  if (port.goal_readers(r.spec->id) == 0) {
    return "its goal reader has not matched";
  }
  return "";
}

}  // namespace

core::Result<Metrics> run_world_only(const Scenario& scenario, const World& world,
                                     const WorldOnlyOptions& options) {
  const SteadyTime wall_start = std::chrono::steady_clock::now();
  LaunchOptions lo;
  lo.dir = options.out_dir / "launch";
  lo.domain_id = options.domain_id;
  lo.can = options.can;
  lo.robot_overlay = options.robot_overlay;
  lo.transport = options.transport;
  lo.interfaces = options.interfaces;
  lo.server_interfaces = options.server_interfaces;
  auto sim_comm = launch_comm(lo, false);
  if (!sim_comm) {
    return sim_comm.error();
  }
  auto launch = write_launch_files(scenario, lo);
  if (!launch) {
    return launch.error();
  }

  // The hardware first: amrd boots its wheel modules as soon as it starts.
  core::SteadyClock clock;
  std::vector<Robot> robots(scenario.robots.size());
  for (std::size_t i = 0; i < robots.size(); ++i) {
    Robot& r = robots[i];
    r.spec = &scenario.robots[i];
    r.interface = launch->robots[i].can_interface;
    auto cfg = config::try_load_robot_config(launch->robots[i].config);
    if (!cfg) {
      return cfg.error();
    }
    auto body = VcanRobotBody::open(*cfg, r.interface, r.spec->start, r.spec->radius_m, clock);
    if (!body) {
      return core::make_error(body.error().code, r.spec->id + ": " + body.error().message);
    }
    r.body = std::move(*body);
    r.lidar = std::make_unique<SimLidar>(LidarConfig{}, 1000 + i);
    r.sequencer = std::make_unique<GoalSequencer>(r.spec->id, r.spec->plan);
  }
  for (Robot& r : robots) {
    r.body->start_modules(kModuleRtPriority);
  }
  if (const std::string why = robots.front().body->modules().refused();
      !why.empty() && options.progress) {
    options.progress(why + "; on a loaded machine TPDOs may then miss their deadline");
  }
  std::atomic<bool> physics_stop{false};
  std::thread physics([&] {
    // 250 Hz: the body moves on the exact arc of the wheel speeds held over each step, so a
    // finer step adds nothing but wake-ups; a late wake-up integrates the time it really
    // missed, so the bodies keep to the wall clock the robots run on.
    SteadyTime last = std::chrono::steady_clock::now();
    SteadyTime next = last;
    while (!physics_stop.load(std::memory_order_acquire)) {
      next += 4ms;
      std::this_thread::sleep_until(next);
      const SteadyTime now = std::chrono::steady_clock::now();
      const double dt = seconds_between(last, now);
      last = now;
      for (Robot& r : robots) {
        r.body->advance(dt);
      }
      if (now - next > 50ms) {
        next = now;
      }
    }
  });
  struct PhysicsJoin {
    std::atomic<bool>& stop;
    std::thread& thread;
    ~PhysicsJoin() {
      stop.store(true, std::memory_order_release);
      if (thread.joinable()) {
        thread.join();
      }
    }
  } physics_join{physics_stop, physics};

  auto port = comm::make_dds_operator_port(*sim_comm, "amr_sim_world");
  if (!port) {
    return core::make_error(port.error().code, "DDS: " + port.error().message);
  }
  for (Robot& r : robots) {
    Inbound* in = r.inbound.get();
    auto on_status = [in](const comm::RobotStatusSample& s) {
      const std::lock_guard lock(in->mutex);
      in->status = s;
    };
    auto on_pose = [in](const comm::RobotPoseSample& p) {
      const std::lock_guard lock(in->mutex);
      in->pose = p;
      ++in->poses;
    };
    if (auto s = (*port)->watch_status(r.spec->id, on_status); !s) {
      return s.error();
    }
    if (auto s = (*port)->watch_pose(r.spec->id, on_pose); !s) {
      return s.error();
    }
  }
  if (options.on_launch) {
    options.on_launch(*launch);
  }

  const auto publish_scans = [&](std::vector<Disc>& others) {
    for (Robot& r : robots) {
      others.clear();
      for (const Robot& o : robots) {
        if (&o != &r) {
          others.push_back({o.body->state().pose.position(), o.body->radius_m()});
        }
      }
      r.lidar->scan(world.world.costs, r.body->state().pose, others, r.scan);
      robot::to_scan_sample(r.scan, realtime_ns(), r.wire);
      if (auto s = (*port)->publish_scan(r.spec->id, r.wire); !s && !r.scan_failed) {
        r.scan_failed = true;
        if (options.progress) {
          options.progress(r.spec->id + ": scan not published: " + s.error().message);
        }
      }
    }
  };
  const auto stopped = [&] { return options.stop != nullptr && options.stop->load(); };

  // Until every robot is up: scans go out (AMCL and the obstacle layers start on them),
  // no goal yet.
  std::vector<Disc> others;
  const SteadyTime ready_deadline =
      wall_start + std::chrono::duration_cast<std::chrono::nanoseconds>(
                       std::chrono::duration<double>(options.ready_timeout_s));
  SteadyTime next_wait_line = std::chrono::steady_clock::now();
  for (;;) {
    publish_scans(others);
    std::string waiting;
    for (Robot& r : robots) {
      if (const std::string why = not_ready(r, **port); !why.empty()) {
        waiting += (waiting.empty() ? "" : "; ") + r.spec->id + ": " + why;
      }
    }
    if (waiting.empty()) {
      break;
    }
    const SteadyTime now = std::chrono::steady_clock::now();
    if (stopped()) {
      return core::make_error(core::ErrorCode::timeout, "stopped before every robot was ready");
    }
    if (now > ready_deadline) {
      return core::make_error(core::ErrorCode::timeout,
                              "robots not ready after " + fixed(options.ready_timeout_s, 0) +
                                  " s (" + waiting +
                                  "); are amr-traffic-server and amrd running "
                                  "with the files in " +
                                  lo.dir.string() + "?");
    }
    if (options.progress && now >= next_wait_line) {
      options.progress(scenario.name + " waiting for robots: " + waiting);
      next_wait_line = now + 5s;
    }
    std::this_thread::sleep_for(100ms);
  }

  std::ofstream trace;
  if (!options.truth_trace.empty()) {
    trace.open(options.truth_trace);
    if (!trace) {
      return core::make_error(core::ErrorCode::io_error,
                              options.truth_trace.string() + ": cannot write the truth trace");
    }
    trace.setf(std::ios::fixed);
    trace.precision(4);
  }
  MetricsRecorder recorder(metrics_inputs(scenario.name, world));
  RunPictures pictures(world, options.out_dir, options.video && options.pictures);

  const SteadyTime t0 = std::chrono::steady_clock::now();
  SteadyTime last = t0;
  SteadyTime next = t0;
  double next_scan_s = 0.0, next_frame_s = 0.0, next_progress_s = 0.0, next_flush_s = 0.5;
  bool time_limit_hit = false;
  std::vector<RobotSample> samples(robots.size());
  while (true) {
    next += 10ms;
    std::this_thread::sleep_until(next);
    const SteadyTime now = std::chrono::steady_clock::now();
    const double t = seconds_between(t0, now);
    const double dt = seconds_between(last, now);
    last = now;
    if (now - next > 100ms) {
      next = now;  // descheduled: do not try to catch up
    }
    const std::int64_t stamp = realtime_ns();
    bool all_done = true;
    for (std::size_t i = 0; i < robots.size(); ++i) {
      Robot& r = robots[i];
      const BodyState body = r.body->state();
      r.truth.push_back({stamp, body.pose});
      while (r.truth.front().stamp_ns < stamp - kTruthHistoryNs) {
        r.truth.pop_front();
      }
      std::optional<comm::RobotStatusSample> status;
      RobotSample& s = samples[i];
      s.estimate.reset();
      s.estimate_truth.reset();
      {
        const std::lock_guard lock(r.inbound->mutex);
        status = r.inbound->status;
        if (r.inbound->pose && r.inbound->poses != r.scored_poses) {
          r.scored_poses = r.inbound->poses;
          if (const auto truth = truth_at(r.truth, r.inbound->pose->stamp_ns)) {
            s.estimate = r.inbound->pose->pose;
            s.estimate_truth = truth;
          }
        }
      }
      if (auto goal = r.sequencer->poll(t, status)) {
        goal->stamp_ns = stamp;
        if (auto ok = (*port)->send_goal(*goal); !ok && options.progress) {
          options.progress(r.spec->id + ": goal not sent: " + ok.error().message);
        }
      }
      s.id = r.spec->id;
      s.pose = body.pose;
      s.speed_m_s = body.velocity.v;
      s.radius_m = r.body->radius_m();
      s.plan_done = r.sequencer->done() && r.sequencer->failed_steps() == 0;
      s.mission_over = r.sequencer->done();
      s.abandoned = r.sequencer->failed_steps();
      s.dwelling = r.sequencer->dwelling();
      all_done = all_done && r.sequencer->done();
    }
    recorder.record(t, dt, samples);
    if (trace.is_open()) {
      const auto mono_ns =
          std::chrono::duration_cast<std::chrono::nanoseconds>(now.time_since_epoch()).count();
      for (const RobotSample& s : samples) {
        trace << mono_ns << ' ' << s.id << ' ' << s.pose.x << ' ' << s.pose.y << ' ' << s.pose.yaw
              << ' ' << s.speed_m_s << '\n';
      }
      if (t >= next_flush_s) {
        next_flush_s += 0.5;
        trace.flush();
      }
    }
    pictures.record(t, samples);
    if (t >= next_scan_s) {
      next_scan_s += 0.1;
      publish_scans(others);
    }
    const auto state_of = [](Robot& r) {
      const std::lock_guard lock(r.inbound->mutex);
      if (!r.inbound->status) {
        return std::make_pair(std::string("unknown"), std::string());
      }
      const comm::RobotStatusSample& st = *r.inbound->status;
      std::string state = st.state;
      if (st.state == "stopped") {  // the control loop holds it: say why
        state += " [" + st.safety + ": " + st.stop_reason +
                 (st.faults.empty() ? "" : ", " + st.faults) + "]";
      }
      return std::make_pair(state, st.waiting_for);
    };
    if (options.pictures && t >= next_frame_s) {
      next_frame_s += 0.2;
      std::vector<RobotView> views;
      for (Robot& r : robots) {
        auto [state, waiting] = state_of(r);
        views.push_back({r.spec->id, r.body->state().pose, r.body->radius_m(), state, waiting});
      }
      pictures.frame(t, views);
    }
    if (options.progress && t >= next_progress_s) {
      next_progress_s += 5.0;
      std::ostringstream line;
      line << scenario.name << " t=" << fixed(t) << " s";
      for (Robot& r : robots) {
        auto [state, waiting] = state_of(r);
        const core::Pose2 p = r.body->state().pose;
        line << " | " << r.spec->id << " " << (r.sequencer->dwelling() ? "dwelling" : state);
        if (!waiting.empty()) {
          line << " for " << waiting;
        }
        line << " (" << fixed(p.x) << ", " << fixed(p.y) << ") step "
             << std::min(r.sequencer->step() + 1, r.sequencer->steps()) << "/"
             << r.sequencer->steps();
      }
      options.progress(line.str());
    }
    if (all_done || stopped()) {
      break;
    }
    if (t >= scenario.time_limit_s) {
      time_limit_hit = true;
      break;
    }
  }

  if (trace.is_open()) {
    trace.close();
  }
  const Metrics metrics = recorder.finish(
      seconds_between(wall_start, std::chrono::steady_clock::now()), time_limit_hit);
  std::ofstream(options.out_dir / "metrics.json") << to_json(metrics) << "\n";
  if (options.pictures) {
    if (auto s = pictures.write_final(options.out_dir / "final.png", metrics); !s) {
      return s.error();
    }
  }
  pictures.close_video();
  for (Robot& r : robots) {
    if (r.sequencer->failed_steps() > 0 && options.progress) {
      options.progress(r.spec->id + ": " + r.sequencer->last_failure());
    }
  }
  if (options.on_finished) {
    options.on_finished(metrics);
  }
  // The robots are still running: their modules and lidar stay until the caller says stop, so
  // they can be shut down cleanly (drives off) rather than lose their hardware.
  while (options.hold && !stopped()) {
    publish_scans(others);
    std::this_thread::sleep_for(100ms);
  }
  return metrics;
}

}  // namespace amr::sim
