#include "amr/sim/fleet_sim.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include "amr/config/config_error.hpp"
#include "amr/costmap/costmap_picture.hpp"
#include "amr/costmap/mask_render.hpp"
#include "amr/robot/operator_feed.hpp"
#include "amr/robot/operator_link.hpp"
#include "amr/robot/robot_node.hpp"
#include "amr/sim/lockstep.hpp"
#include "amr/sim/run_pictures.hpp"
#include "amr/sim/run_trace.hpp"
#include "amr/sim/sim_robot.hpp"

namespace amr::sim {

namespace {

using std::chrono::milliseconds;

struct Robot {
  const ScenarioRobot* spec = nullptr;
  config::RobotConfig config;
  std::unique_ptr<SimRobotHardware> hardware;
  std::unique_ptr<comm::RobotPort> port;
  std::unique_ptr<robot::RobotInbox> inbox;
  std::unique_ptr<robot::RobotNode> node;
  std::unique_ptr<comm::DaemonPort> daemon;  ///< realtime transports: status and plan out
  std::unique_ptr<robot::OperatorFeed> feed;
  localization::LaserScan scan;
  std::vector<core::Vec2> trail;
};

/// What amrd tells operators, from a simulated robot (wall-clock stamps, as amrd's).
void publish_operator_view(Robot& r, core::Nanoseconds now) {
  const std::int64_t wall = std::chrono::duration_cast<std::chrono::nanoseconds>(
                                std::chrono::system_clock::now().time_since_epoch())
                                .count();
  std::string problem;
  (void)r.feed->send_status(
      robot::make_status(r.spec->id, r.node->status(), r.node->control_outputs(), {}, wall), now,
      problem);
  r.feed->send_plan(r.spec->id, r.node->plan(), now, wall, problem);
  if (!problem.empty()) {
    std::fprintf(stderr, "amr sim: %s: %s\n", r.spec->id.c_str(), problem.c_str());
  }
}

core::Result<config::RobotConfig> robot_config(const ScenarioRobot& spec,
                                               const FleetSimOptions& options) {
  config::RobotConfig c;
  if (!spec.config.empty()) {
    auto loaded = config::try_load_robot_config(spec.config);
    if (!loaded) {
      return loaded.error();
    }
    c = std::move(*loaded);
  }
  if (options.dwa_params) {
    auto dwa = config::try_load_dwa_file(*options.dwa_params);
    if (!dwa) {
      return dwa.error();
    }
    c.dwa = *dwa;
  }
  c.costmap.robot_radius_m = spec.radius_m;
  return c;
}

robot::Mission mission_of(const ScenarioRobot& spec) {
  robot::Mission m;
  for (const PlanStep& s : spec.plan) {
    robot::MissionStep step;
    step.kind = s.kind == PlanStep::Kind::dwell ? robot::MissionStep::Kind::dwell
                                                : robot::MissionStep::Kind::go_to;
    step.goal = s.goal;
    step.dwell_s = s.dwell_s;
    m.push_back(step);
  }
  return m;
}

std::string fixed(double v, int digits = 1) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(digits);
  o << v;
  return o.str();
}

}  // namespace

core::Result<Metrics> run_fleet_sim(const Scenario& scenario, const World& world,
                                    SimTransport& transport, core::SimClock& clock,
                                    const FleetSimOptions& options) {
  const auto wall_start = std::chrono::steady_clock::now();
  std::error_code ec;
  std::filesystem::create_directories(options.out_dir, ec);
  if (ec) {
    return core::make_error(core::ErrorCode::io_error,
                            options.out_dir.string() + ": cannot create: " + ec.message());
  }

  // Hardware and comm ports first: the server's latched topics (map, masks, regions) reach
  // each robot before its node is built, exactly as on a real site.
  std::vector<Robot> robots(scenario.robots.size());
  for (std::size_t i = 0; i < robots.size(); ++i) {
    Robot& r = robots[i];
    r.spec = &scenario.robots[i];
    auto cfg = robot_config(*r.spec, options);
    if (!cfg) {
      return core::make_error(cfg.error().code, r.spec->id + ": " + cfg.error().message);
    }
    r.config = std::move(*cfg);
    r.hardware = std::make_unique<SimRobotHardware>(r.config, clock, r.spec->start,
                                                    r.spec->radius_m, 1000 + i);
    auto port = transport.make_robot_port(r.spec->id);
    if (!port) {
      return core::make_error(port.error().code, r.spec->id + ": " + port.error().message);
    }
    r.port = std::move(*port);
    auto daemon = transport.make_daemon_port(r.spec->id);
    if (!daemon) {
      return core::make_error(daemon.error().code, r.spec->id + ": " + daemon.error().message);
    }
    r.daemon = std::move(*daemon);
    if (r.daemon) {
      r.feed = std::make_unique<robot::OperatorFeed>(*r.daemon);
    }
    r.inbox = std::make_unique<robot::RobotInbox>();
    if (auto s = r.port->start(r.inbox->handlers()); !s) {
      return core::make_error(s.error().code, r.spec->id + ": " + s.error().message);
    }
  }
  const auto map_deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  for (;;) {
    transport.exchange();
    bool all = true;
    for (const Robot& r : robots) {
      all = all && r.inbox->latest_map().has_value();
    }
    if (all) {
      break;
    }
    if (std::chrono::steady_clock::now() > map_deadline) {
      return core::make_error(core::ErrorCode::timeout,
                              "the traffic server's /map did not reach every robot in 20 s");
    }
    std::this_thread::sleep_for(milliseconds(transport.realtime() ? 20 : 0));
  }
  for (std::size_t i = 0; i < robots.size(); ++i) {
    Robot& r = robots[i];
    robot::RobotNodeOptions o;
    o.robot_id = r.spec->id;
    o.priority = r.spec->priority;
    o.config = r.config;
    o.layers = scenario.layers;
    o.initial_pose = r.spec->start;
    o.session = 1;
    o.amcl_seed = 0x5EED0000ULL + i;
    const auto map = r.inbox->latest_map();
    r.node = std::make_unique<robot::RobotNode>(std::move(o), r.hardware->driver(), *r.port,
                                                *r.inbox, *map);
    r.node->set_mission(mission_of(*r.spec));
  }

  // Boot the wheel modules through the real driver (NMT, SDO configuration, heartbeat).
  const auto boot_limit = clock.now() + std::chrono::seconds(10);
  for (bool booted = false; !booted;) {
    if (clock.now() > boot_limit) {
      return core::make_error(core::ErrorCode::timeout, "wheel modules did not boot in 10 s");
    }
    clock.advance(milliseconds(1));
    booted = true;
    for (Robot& r : robots) {
      r.hardware->step(clock.now(), 0.0);
      booted =
          r.node->poll_boot(clock.now()) == firmware_if::WheelModuleDriver::BootProgress::done &&
          booted;
    }
  }

  MetricsRecorder recorder(metrics_inputs(scenario.name, world));
  RunPictures pictures(world, options.out_dir, options.video);

  const core::Nanoseconds t0 = clock.now();
  const auto sim_s = [&](core::Nanoseconds t) { return core::to_seconds(t - t0); };
  LockstepScheduler scheduler(clock);
  const auto period = [](double s) { return core::from_seconds(s); };
  const double control_period_s = 1.0 / robots.front().config.control.rate_hz;
  // Order within an instant is the order of add(): control before wheels before the rest.
  scheduler.add("control_begin", period(control_period_s), [&](core::Nanoseconds now) {
    for (Robot& r : robots) {
      r.node->control_begin(now);
    }
  });
  scheduler.add("wheels", milliseconds(1), [&](core::Nanoseconds now) {
    for (Robot& r : robots) {
      r.hardware->step(now, 0.001);
    }
  });
  scheduler.add(
      "control_end", period(control_period_s),
      [&](core::Nanoseconds now) {
        for (Robot& r : robots) {
          r.node->control_end(now);
        }
      },
      milliseconds(1));
  std::vector<Disc> others;
  scheduler.add(
      "lidar", milliseconds(100),
      [&](core::Nanoseconds now) {
        for (Robot& r : robots) {
          others.clear();
          for (const Robot& o : robots) {
            if (&o != &r) {
              others.push_back({o.hardware->body.pose.position(), o.hardware->body.radius_m});
            }
          }
          r.hardware->lidar.scan(world.world.costs, r.hardware->body.pose, others, r.scan);
          r.node->on_scan(r.scan, now);
        }
      },
      milliseconds(2));
  scheduler.add(
      "costmap", milliseconds(50),
      [&](core::Nanoseconds now) {
        for (Robot& r : robots) {
          r.node->compose(now);
        }
      },
      milliseconds(3));
  scheduler.add(
      "planning", milliseconds(100),
      [&](core::Nanoseconds now) {
        for (Robot& r : robots) {
          r.node->plan_cycle(now);
          if (r.feed) {
            publish_operator_view(r, now);
          }
        }
      },
      milliseconds(4));
  scheduler.add(
      "comm", milliseconds(10), [&](core::Nanoseconds) { transport.exchange(); }, milliseconds(5));

  std::vector<RobotSample> samples(robots.size());
  bool all_done = false;
  scheduler.add(
      "metrics", milliseconds(10),
      [&](core::Nanoseconds now) {
        all_done = true;
        for (std::size_t i = 0; i < robots.size(); ++i) {
          Robot& r = robots[i];
          const robot::RobotStatus st = r.node->status();
          RobotSample& s = samples[i];
          s.id = r.spec->id;
          s.pose = r.hardware->body.pose;
          s.speed_m_s = r.hardware->body.velocity.v;
          s.radius_m = r.hardware->body.radius_m;
          s.estimate = st.localized ? std::optional<core::Pose2>(r.node->pose()) : std::nullopt;
          s.plan_done = st.mission_done && st.failed_steps == 0;
          s.dwelling = st.state == robot::NodeState::dwelling;
          s.mission_over = st.mission_done;
          s.abandoned = st.failed_steps;
          s.waiting_for_region = st.waiting_for;
          s.activity = std::string(robot::to_string(st.state));
          if (!st.waiting_for.empty()) {
            s.activity += " " + st.waiting_for;
          }
          if (st.state == robot::NodeState::driving && st.local_planner != "ok") {
            s.activity += " [dwa: " + st.local_planner + "]";
          }
          if (!st.last_problem.empty()) {
            s.activity += " (" + st.last_problem + ")";
          }
          all_done = all_done && st.mission_done;
        }
        recorder.record(sim_s(now), 0.01, samples);
        pictures.record(sim_s(now), samples);
      },
      milliseconds(6));
  scheduler.add(
      "frames", milliseconds(200),
      [&](core::Nanoseconds now) {
        std::vector<RobotView> views;
        for (Robot& r : robots) {
          const robot::RobotStatus st = r.node->status();
          views.push_back({r.spec->id, r.hardware->body.pose, r.hardware->body.radius_m,
                           std::string(robot::to_string(st.state)), st.waiting_for});
        }
        pictures.frame(sim_s(now), views);
      },
      milliseconds(7));
  std::optional<RunTrace> trace;
  if (options.trace) {
    try {
      trace.emplace(*options.trace, robots.size());
    } catch (const std::runtime_error& e) {
      return core::make_error(core::ErrorCode::io_error, e.what());
    }
    scheduler.add("trace", milliseconds(100), [&](core::Nanoseconds now) {
      for (std::size_t i = 0; i < robots.size(); ++i) {
        Robot& r = robots[i];
        std::vector<std::string> may_enter;
        for (const auto& reg : world.regions) {
          if (r.node->region_client().may_enter(reg.id)) {
            may_enter.push_back(reg.id);
          }
        }
        trace->observe(sim_s(now), i, r.spec->id, r.node->status(), r.hardware->body.pose,
                       may_enter);
      }
    });
  }
  std::size_t next_snapshot = 0;
  std::vector<double> snapshot_times =
      options.pictures ? options.snapshot_times_s : std::vector<double>{};
  scheduler.add(
      "snapshots", milliseconds(100),
      [&](core::Nanoseconds now) {
        if (next_snapshot >= snapshot_times.size() ||
            sim_s(now) + 1e-9 < snapshot_times[next_snapshot]) {
          return;
        }
        for (Robot& r : robots) {
          const auto snap = r.node->local_costmap().acquire();
          if (!snap || snap->version() == 0) {
            continue;
          }
          costmap::GrantState grants;
          for (const auto& reg : world.regions) {
            if (r.node->region_client().may_enter(reg.id)) {
              grants.held_by_me.push_back(reg.id);
            }
          }
          const auto& costs = snap->costs();
          const auto rgb =
              costmap::costmap_picture(costs, core::Grid<std::uint16_t>{}, world.regions, grants,
                                       r.node->pose(), r.hardware->body.radius_m);
          const auto file = options.out_dir / ("costmap_" + r.spec->id + "_" +
                                               fixed(snapshot_times[next_snapshot], 0) + ".png");
          (void)costmap::write_rgb_image(file, costs.width(), costs.height(), rgb);
        }
        ++next_snapshot;
      },
      milliseconds(8));

  const core::Nanoseconds end = t0 + core::from_seconds(scenario.time_limit_s);
  const auto run_wall_start = std::chrono::steady_clock::now();
  double next_progress_s = 0.0;
  bool time_limit_hit = false;
  while (true) {
    const core::Nanoseconds now = scheduler.step();
    if (transport.realtime()) {
      const auto due =
          run_wall_start + std::chrono::duration_cast<std::chrono::nanoseconds>(
                               std::chrono::duration<double>(sim_s(now) / options.speed));
      std::this_thread::sleep_until(due);
    }
    if (options.progress && sim_s(now) >= next_progress_s) {
      next_progress_s += 5.0;
      std::ostringstream line;
      line << scenario.name << " t=" << fixed(sim_s(now)) << " s";
      for (Robot& r : robots) {
        const robot::RobotStatus st = r.node->status();
        line << " | " << r.spec->id << " " << robot::to_string(st.state);
        if (!st.waiting_for.empty()) {
          line << " for " << st.waiting_for;
        }
        if (st.state == robot::NodeState::driving && st.local_planner != "ok") {
          line << " [dwa: " << st.local_planner << "]";
        }
        line << " (" << fixed(r.hardware->body.pose.x) << ", " << fixed(r.hardware->body.pose.y)
             << ") step " << std::min(st.step + 1, st.steps) << "/" << st.steps;
      }
      options.progress(line.str());
    }
    if (all_done) {
      break;
    }
    if (now >= end) {
      time_limit_hit = true;
      break;
    }
  }
  for (Robot& r : robots) {
    r.node->shutdown(clock.now());
  }
  transport.exchange();

  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  Metrics metrics = recorder.finish(wall_s, time_limit_hit);
  std::ofstream(options.out_dir / "metrics.json") << to_json(metrics) << "\n";
  if (options.pictures) {
    if (auto s = pictures.write_final(options.out_dir / "final.png", metrics); !s) {
      return s.error();
    }
  }
  pictures.close_video();
  for (Robot& r : robots) {
    const robot::RobotStatus st = r.node->status();
    if (!st.last_problem.empty() && options.progress) {
      options.progress(r.spec->id + ": last problem: " + st.last_problem);
    }
  }
  return metrics;
}

}  // namespace amr::sim
