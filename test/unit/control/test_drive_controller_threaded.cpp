// The control loop as amrd runs it: DriveController in a PeriodicLoop, the wheel modules
// emulated on their own threads, a planner thread writing commands and a monitor thread
// reading outputs, all at once (run under ThreadSanitizer in CI).
#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <thread>
#include <vector>

#include "amr/control/drive_controller.hpp"
#include "amr/control/periodic_loop.hpp"
#include "amr/firmware_if/emulator/wheel_module_emulator.hpp"
#include "amr/hal/virtual_can_bus.hpp"

namespace amr::control {
namespace {

using namespace std::chrono_literals;

TEST(DriveControllerThreaded, PlannerLoopAndMonitorRunConcurrently) {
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
  config::ControlConfig control;
  control.rate_hz = 200.0;
  DriveController controller(driver, {}, control);

  PeriodicLoop loop({"control", 200.0, {}, 20},
                    [&](core::Nanoseconds now) { controller.cycle(now); });
  loop.start();
  std::atomic<std::uint64_t> regressions{0};
  threads.emplace_back([&] {  // planner: fresh commands at ~100 Hz
    while (!stop) {
      controller.command({{0.3, 0.1}, clock.now()});
      std::this_thread::sleep_for(10ms);
    }
  });
  threads.emplace_back([&] {  // monitor: outputs never go backwards
    std::uint64_t last = 0;
    while (!stop) {
      const auto out = controller.outputs();
      if (out.cycles < last || out.odometry.updates > out.cycles) {
        ++regressions;
      }
      last = out.cycles;
      std::this_thread::sleep_for(1ms);
    }
  });
  // Drive until the loop reports driving (bounded), then e-stop from another thread.
  for (int i = 0; i < 400 && controller.outputs().state != SafetyState::driving; ++i) {
    std::this_thread::sleep_for(5ms);
  }
  EXPECT_EQ(controller.outputs().state, SafetyState::driving);
  controller.set_estop(true);
  for (int i = 0; i < 400 && controller.outputs().mode != DriveMode::quick_stop; ++i) {
    std::this_thread::sleep_for(5ms);
  }
  EXPECT_EQ(controller.outputs().mode, DriveMode::quick_stop);
  loop.stop();
  stop = true;
  for (auto& t : threads) {
    t.join();
  }
  EXPECT_EQ(regressions.load(), 0U);
  EXPECT_GT(loop.stats().cycles, 0U);
}

}  // namespace
}  // namespace amr::control
