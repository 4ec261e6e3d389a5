// RobotNode the way amrd runs it: control in a PeriodicLoop, localization, costmap and
// planning each on their own thread, the wheel modules emulated on theirs, the comm port on
// the in-process bus pumped by a fifth thread. Run under ThreadSanitizer in CI: the steps
// share data only through the single-writer buffers RobotNode documents.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <memory>
#include <thread>
#include <vector>

#include "amr/comm/inprocess_bus.hpp"
#include "amr/control/periodic_loop.hpp"
#include "amr/core/cost_values.hpp"
#include "amr/firmware_if/emulator/wheel_module_emulator.hpp"
#include "amr/hal/virtual_can_bus.hpp"
#include "amr/localization/ray_caster.hpp"
#include "amr/robot/robot_node.hpp"
#include "room_map.hpp"

namespace amr::robot {
namespace {

using namespace std::chrono_literals;

using testing::room;

TEST(RobotNodeThreaded, StepsOnTheirOwnThreadsDriveTowardsTheGoal) {
  core::SteadyClock clock;
  hal::VirtualCanHub hub(clock, 1 << 14);
  auto master = hub.connect("master");
  std::vector<std::unique_ptr<hal::VirtualCanBus>> ports;
  std::vector<std::unique_ptr<firmware_if::emulator::WheelModuleEmulator>> modules;
  for (std::uint8_t node : {std::uint8_t{1}, std::uint8_t{2}}) {
    ports.push_back(hub.connect("node" + std::to_string(node)));
    firmware_if::emulator::EmulatorConfig ec;
    ec.node_id = node;
    modules.push_back(
        std::make_unique<firmware_if::emulator::WheelModuleEmulator>(*ports.back(), ec));
  }
  std::atomic<bool> stop{false};
  std::vector<std::thread> threads;
  for (auto& m : modules) {
    threads.emplace_back([&, emu = m.get()] { emu->run(clock, stop, 500us); });
  }
  firmware_if::DriverConfig dc;
  dc.tpdo_deadline = 2ms;
  firmware_if::WheelModuleDriver driver(*master, clock, dc);
  ASSERT_TRUE(driver.boot().ok()) << driver.boot_error().message;

  comm::InProcessBus bus;
  auto port = bus.make_robot_port("amr_a");
  ASSERT_TRUE(port);
  RobotInbox inbox;
  ASSERT_TRUE((*port)->start(inbox.handlers()));
  const comm::Grid8Sample map = room();
  RobotNodeOptions o;
  o.robot_id = "amr_a";
  o.initial_pose = {1.0, 2.0, 0.0};
  o.layers = {"static", "obstacle", "inflation"};
  o.config.amcl.max_particles = 300;
  o.config.amcl.min_particles = 100;
  RobotNode node(o, driver, **port, inbox, map);
  node.set_mission({{MissionStep::Kind::go_to, {3.5, 2.0, 0.0}, 0.0}});

  control::PeriodicLoop control({"control", 100.0, {}, 20},
                                [&](core::Nanoseconds now) { node.control_cycle(now); });
  control.start();
  threads.emplace_back([&] {  // localization: scans from the odometry pose (no world physics)
    localization::LaserScan scan;
    scan.angle_min = -3.14;
    scan.angle_increment = 6.28 / 90;
    scan.range_max = 8.0;
    while (!stop) {
      localization::cast_scan(map.grid, node.pose(), 90, scan);
      node.on_scan(scan, clock.now());
      std::this_thread::sleep_for(100ms);
    }
  });
  threads.emplace_back([&] {  // costmap
    while (!stop) {
      node.compose(clock.now());
      std::this_thread::sleep_for(50ms);
    }
  });
  threads.emplace_back([&] {  // planning
    while (!stop) {
      node.plan_cycle(clock.now());
      std::this_thread::sleep_for(100ms);
    }
  });
  threads.emplace_back([&] {  // comm
    while (!stop) {
      (void)bus.pump();
      std::this_thread::sleep_for(10ms);
    }
  });
  std::atomic<int> status_reads{0};
  threads.emplace_back([&] {  // operator: status from yet another thread
    while (!stop) {
      const RobotStatus s = node.status();
      status_reads += s.steps == 1 ? 1 : 0;
      std::this_thread::sleep_for(20ms);
    }
  });

  double travelled = 0.0;
  for (int i = 0; i < 300 && travelled < 0.5; ++i) {
    std::this_thread::sleep_for(20ms);
    travelled = node.control_outputs().odometry.pose.x;
  }
  node.controller().set_estop(true);
  std::this_thread::sleep_for(200ms);
  control.stop();
  stop = true;
  for (auto& t : threads) {
    t.join();
  }
  EXPECT_GE(travelled, 0.5) << "state " << to_string(node.status().state)
                            << ", problem: " << node.status().last_problem;
  EXPECT_GT(status_reads.load(), 0);
}

}  // namespace
}  // namespace amr::robot
