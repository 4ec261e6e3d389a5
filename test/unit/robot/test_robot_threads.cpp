// RobotThreads as amrd runs it: control, localization, costmap and planning threads; emulated
// wheel modules on a VirtualWheelRig; goals posted from another thread through GoalIntake; a
// clean stop with the drives powered off. Run under ThreadSanitizer in CI.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "amr/comm/inprocess_bus.hpp"
#include "amr/core/cost_values.hpp"
#include "amr/firmware_if/emulator/virtual_wheel_rig.hpp"
#include "amr/localization/ray_caster.hpp"
#include "amr/robot/operator_link.hpp"
#include "amr/robot/robot_threads.hpp"
#include "room_map.hpp"

namespace amr::robot {
namespace {

using namespace std::chrono_literals;

using testing::room;

struct Rig {
  core::SteadyClock clock;
  config::RobotConfig config;
  firmware_if::emulator::VirtualWheelRig wheels{config.can, config.wheels, clock};
  std::unique_ptr<firmware_if::WheelModuleDriver> driver;
  comm::InProcessBus bus;
  std::unique_ptr<comm::RobotPort> port;
  RobotInbox inbox;
  comm::Grid8Sample map = room();

  Rig() {
    wheels.start(500us);
    firmware_if::DriverConfig dc = firmware_if::DriverConfig::from_config(config.can);
    dc.tpdo_deadline = 4ms;
    driver = std::make_unique<firmware_if::WheelModuleDriver>(wheels.master_port(), clock, dc);
    auto made = bus.make_robot_port("amr_a");
    port = std::move(*made);
    (void)port->start(inbox.handlers());
  }
  RobotNodeOptions options() const {
    RobotNodeOptions o;
    o.robot_id = "amr_a";
    o.initial_pose = {1.0, 2.0, 0.0};
    o.layers = {"static", "obstacle", "inflation"};
    o.config = config;
    o.config.amcl.max_particles = 300;
    o.config.amcl.min_particles = 100;
    o.config.control.tpdo_miss_limit = 25;  // a busy (sanitized) machine, unprivileged threads
    return o;
  }
};

TEST(RobotThreads, AGoalPostedFromAnotherThreadIsDrivenToAndTheStopPowersTheDrivesOff) {
  Rig rig;
  ASSERT_TRUE(rig.driver->boot().ok()) << rig.driver->boot_error().message;
  RobotNode node(rig.options(), *rig.driver, *rig.port, rig.inbox, rig.map);
  GoalIntake goals;
  std::atomic<int> decisions{0};
  std::atomic<int> accepted{0};
  RobotThreads::Options to;
  to.control_rate_hz = 100.0;
  to.before_plan = [&](core::Nanoseconds) {
    if (goals.pending()) {
      for (const auto& d : goals.apply(node, rig.map.grid)) {
        ++decisions;
        accepted += d.accepted ? 1 : 0;
      }
    }
  };
  RobotThreads threads(node, to);
  threads.start();

  std::atomic<bool> stop{false};
  std::thread lidar([&] {  // scans from the odometry pose, as a lidar driver would post them
    localization::LaserScan scan;
    scan.angle_min = -3.14;
    scan.angle_increment = 6.28 / 90;
    scan.range_max = 8.0;
    while (!stop) {
      localization::cast_scan(rig.map.grid, node.pose(), 90, scan);
      threads.post_scan(scan);
      std::this_thread::sleep_for(100ms);
    }
  });
  std::thread comm([&] {
    while (!stop) {
      (void)rig.bus.pump();
      std::this_thread::sleep_for(10ms);
    }
  });
  std::thread operator_thread([&] {  // a listener thread of the daemon port
    goals.post_rejected(7, "goal.x_m: expected a finite number, got nan");
    comm::GoalSample outside{"amr_a", 8, 0, {40.0, 2.0, 0.0}};
    goals.post(outside);
    comm::GoalSample good{"amr_a", 9, 0, {3.5, 2.0, 0.0}};
    goals.post(good);
  });
  operator_thread.join();

  double travelled = 0.0;
  for (int i = 0; i < 500 && travelled < 0.5; ++i) {
    std::this_thread::sleep_for(20ms);
    travelled = node.control_outputs().odometry.pose.x;
  }
  EXPECT_GE(travelled, 0.5) << to_string(node.status().state) << ": " << node.status().last_problem;
  EXPECT_EQ(decisions.load(), 3);
  EXPECT_EQ(accepted.load(), 1);
  EXPECT_GT(threads.scans_processed(), 0U);

  // The clean stop amrd does: planning off, zero command, control off, drives disabled.
  threads.stop_planning();
  node.shutdown(rig.clock.now());
  for (int i = 0; i < 150; ++i) {
    node.controller().command({core::Twist2{}, rig.clock.now()});
    std::this_thread::sleep_for(10ms);
    if (std::abs(node.control_outputs().odometry.velocity.v) < 0.005) {
      break;
    }
  }
  threads.stop_control();
  rig.driver->set_disabled(true);
  for (int i = 0; i < 50 && !rig.driver->all_disabled(); ++i) {
    (void)rig.driver->cycle();
    std::this_thread::sleep_for(10ms);
  }
  EXPECT_TRUE(rig.driver->all_disabled());
  for (std::size_t i = 0; i < 2; ++i) {
    const auto s = rig.wheels.snapshot(i);
    EXPECT_EQ(s.state, firmware_if::cia402::State::ready_to_switch_on);
    EXPECT_EQ(s.target_velocity, 0);
  }
  stop = true;
  lidar.join();
  comm.join();
  rig.wheels.stop();
}

TEST(RobotThreads, WithoutScansTheCostmapWindowFollowsTheOdometry) {
  Rig rig;
  ASSERT_TRUE(rig.driver->boot().ok()) << rig.driver->boot_error().message;
  RobotNode node(rig.options(), *rig.driver, *rig.port, rig.inbox, rig.map);
  node.set_mission({{MissionStep::Kind::go_to, {4.5, 2.0, 0.0}, 0.0}});
  RobotThreads threads(node, {});
  threads.start();
  std::atomic<bool> stop{false};
  std::thread comm([&] {
    while (!stop) {
      (void)rig.bus.pump();
      std::this_thread::sleep_for(10ms);
    }
  });
  // 3.5 m, more than the default 10 m window's half width from the start minus the blocked
  // look-ahead: without on_no_scan() the window would stay at the start and block the path.
  bool done = false;
  for (int i = 0; i < 1500 && !done; ++i) {
    std::this_thread::sleep_for(20ms);
    done = node.status().mission_done;
  }
  threads.stop_planning();
  threads.stop_control();
  stop = true;
  comm.join();
  const RobotStatus s = node.status();
  EXPECT_TRUE(s.mission_done);
  EXPECT_EQ(s.failed_steps, 0U) << s.last_problem;
  EXPECT_EQ(threads.scans_processed(), 0U);
  EXPECT_NEAR(node.pose().x, 4.5, 0.3);
}

}  // namespace
}  // namespace amr::robot
