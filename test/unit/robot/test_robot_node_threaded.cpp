// RobotNode the way amrd runs it: control in a PeriodicLoop, localization, costmap and
// planning each on their own thread, the wheel modules emulated on theirs, the comm port on
// the in-process bus pumped by a fifth thread. Run under ThreadSanitizer in CI: the steps
// share data only through the single-writer buffers RobotNode documents.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <functional>
#include <memory>
#include <thread>
#include <vector>

#include "amr/comm/inprocess_bus.hpp"
#include "amr/control/periodic_loop.hpp"
#include "amr/core/cost_values.hpp"
#include "amr/firmware_if/emulator/wheel_module_emulator.hpp"
#include "amr/hal/virtual_can_bus.hpp"
#include "amr/localization/ray_caster.hpp"
#include "amr/planning/dwa_params_watcher.hpp"
#include "amr/robot/robot_node.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "room_map.hpp"

namespace amr::robot {
namespace {

using namespace std::chrono_literals;

using testing::room;

/// One robot as amrd runs it: emulated wheel modules on their threads, control in a
/// PeriodicLoop, localization, costmap, planning, comm and an operator each on their own.
class ThreadedRobot {
 public:
  explicit ThreadedRobot(const planning::DwaParamsWatcher* dwa_source = nullptr)
      : hub_(clock_, 1 << 14), master_(hub_.connect("master")), map_(room()) {
    for (std::uint8_t node : {std::uint8_t{1}, std::uint8_t{2}}) {
      ports_.push_back(hub_.connect("node" + std::to_string(node)));
      firmware_if::emulator::EmulatorConfig ec;
      ec.node_id = node;
      modules_.push_back(
          std::make_unique<firmware_if::emulator::WheelModuleEmulator>(*ports_.back(), ec));
    }
    for (auto& m : modules_) {
      threads_.emplace_back([this, emu = m.get()] { emu->run(clock_, stop_, 500us); });
    }
    firmware_if::DriverConfig dc;
    dc.tpdo_deadline = 2ms;
    driver_ = std::make_unique<firmware_if::WheelModuleDriver>(*master_, clock_, dc);
    booted_ = driver_->boot().ok();
    auto port = bus_.make_robot_port("amr_a");
    if (!booted_ || !port || !(*port)->start(inbox_.handlers())) {
      booted_ = false;
      return;
    }
    port_ = std::move(*port);
    RobotNodeOptions o;
    o.robot_id = "amr_a";
    o.initial_pose = {1.0, 2.0, 0.0};
    o.layers = {"static", "obstacle", "inflation"};
    o.config.amcl.max_particles = 300;
    o.config.amcl.min_particles = 100;
    node_ = std::make_unique<RobotNode>(o, *driver_, *port_, inbox_, map_);
    node_->set_dwa_source(dwa_source);
    node_->set_mission({{MissionStep::Kind::go_to, {5.0, 2.0, 0.0}, 0.0}});
    control_ = std::make_unique<control::PeriodicLoop>(
        control::PeriodicLoop::Options{"control", 100.0, {}, 20},
        [this](core::Nanoseconds now) { node_->control_cycle(now); });
    control_->start();
    threads_.emplace_back([this] {  // localization: scans from the odometry pose
      localization::LaserScan scan;
      scan.angle_min = -3.14;
      scan.angle_increment = 6.28 / 90;
      scan.range_max = 8.0;
      while (!stop_) {
        localization::cast_scan(map_.grid, node_->pose(), 90, scan);
        node_->on_scan(scan, clock_.now());
        std::this_thread::sleep_for(100ms);
      }
    });
    every(50ms, [this] { node_->compose(clock_.now()); });      // costmap
    every(100ms, [this] { node_->plan_cycle(clock_.now()); });  // planning
    every(10ms, [this] { (void)bus_.pump(); });                 // comm
    every(20ms, [this] {                                        // operator: status
      status_reads_ += node_->status().steps == 1 ? 1 : 0;
    });
  }
  ~ThreadedRobot() {
    if (node_) {
      node_->controller().set_estop(true);
      std::this_thread::sleep_for(200ms);
      control_->stop();
    }
    stop_ = true;
    for (auto& t : threads_) {
      t.join();
    }
  }
  ThreadedRobot(const ThreadedRobot&) = delete;
  ThreadedRobot& operator=(const ThreadedRobot&) = delete;

  bool booted() const { return booted_; }
  RobotNode& node() { return *node_; }
  int status_reads() const { return status_reads_.load(); }

 private:
  void every(std::chrono::milliseconds period, std::function<void()> step) {
    threads_.emplace_back([this, period, step = std::move(step)] {
      while (!stop_) {
        step();
        std::this_thread::sleep_for(period);
      }
    });
  }

  core::SteadyClock clock_;
  hal::VirtualCanHub hub_;
  std::unique_ptr<hal::VirtualCanBus> master_;
  std::vector<std::unique_ptr<hal::VirtualCanBus>> ports_;
  std::vector<std::unique_ptr<firmware_if::emulator::WheelModuleEmulator>> modules_;
  std::unique_ptr<firmware_if::WheelModuleDriver> driver_;
  comm::InProcessBus bus_;
  std::unique_ptr<comm::RobotPort> port_;
  RobotInbox inbox_;
  comm::Grid8Sample map_;
  std::unique_ptr<RobotNode> node_;
  std::unique_ptr<control::PeriodicLoop> control_;
  std::atomic<bool> stop_{false};
  std::atomic<int> status_reads_{0};
  bool booted_ = false;
  std::vector<std::thread> threads_;
};

TEST(RobotNodeThreaded, StepsOnTheirOwnThreadsDriveTowardsTheGoal) {
  ThreadedRobot robot;
  ASSERT_TRUE(robot.booted());
  double travelled = 0.0;
  for (int i = 0; i < 300 && travelled < 0.5; ++i) {
    std::this_thread::sleep_for(20ms);
    travelled = robot.node().control_outputs().odometry.pose.x - 1.0;
  }
  EXPECT_GE(travelled, 0.5) << "state " << to_string(robot.node().status().state)
                            << ", problem: " << robot.node().status().last_problem;
  EXPECT_GT(robot.status_reads(), 0);
}

TEST(RobotNodeThreaded, ADwaFileEditedWhileDrivingCapsTheNextCommands) {
  const test_support::TempDir dir;
  const auto file = dir.write("dwa.yaml", "max_vel_x: 0.5\n");
  planning::DwaParamsWatcher watcher(file);
  ThreadedRobot robot(&watcher);
  ASSERT_TRUE(robot.booted());
  double fastest = 0.0;
  for (int i = 0; i < 200 && fastest < 0.3; ++i) {
    std::this_thread::sleep_for(20ms);
    fastest = std::max(fastest, robot.node().control_outputs().odometry.velocity.v);
  }
  ASSERT_GE(fastest, 0.3) << "never got going: " << robot.node().status().last_problem;

  // An invalid edit is refused and the robot keeps its set; a valid one applies while it runs.
  dir.write("dwa.yaml", "max_vel_x: -1\n");
  EXPECT_FALSE(watcher.reload_now().ok());
  dir.write("dwa.yaml", "max_vel_x: 0.12\n");
  ASSERT_TRUE(watcher.reload_now().ok()) << watcher.last_error();
  // The next plan cycle takes the set; the command then ramps down at decel_lim_x. Polled,
  // because a sanitizer build on a loaded machine runs the cycles late.
  const auto commanded = [&] { return robot.node().control_outputs().commanded.v; };
  bool capped = false;
  for (int i = 0; i < 500 && !capped; ++i) {
    std::this_thread::sleep_for(10ms);
    capped = commanded() <= 0.12 + 1e-3;
  }
  ASSERT_TRUE(capped) << "the reloaded max_vel_x did not reach the planner: " << commanded();
  double fastest_after = 0.0;
  for (int i = 0; i < 100; ++i) {
    std::this_thread::sleep_for(10ms);
    fastest_after = std::max(fastest_after, commanded());
  }
  EXPECT_LE(fastest_after, 0.12 + 1e-3);
  EXPECT_GT(fastest_after, 0.02) << "stopped instead of driving slower: "
                                 << robot.node().status().last_problem;
}

}  // namespace
}  // namespace amr::robot
