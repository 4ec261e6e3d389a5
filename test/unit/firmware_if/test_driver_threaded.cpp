#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "amr/firmware_if/emulator/wheel_module_emulator.hpp"
#include "amr/firmware_if/wheel_module_driver.hpp"
#include "amr/hal/virtual_can_bus.hpp"

namespace amr::firmware_if {
namespace {

// Real time: the emulators run in their own threads (run()), the driver boots and cycles at
// 100 Hz on SteadyClock in the test thread. VirtualCanBus is the only shared object.
TEST(WheelModuleDriverThreaded, BootsAndDrivesEmulatorsRunningInTheirOwnThreads) {
  core::SteadyClock clock;
  hal::VirtualCanHub hub(clock, 1 << 14);
  auto master = hub.connect("master");
  auto port1 = hub.connect("node1");
  auto port2 = hub.connect("node2");
  emulator::EmulatorConfig c1, c2;
  c1.node_id = 1;
  c2.node_id = 2;
  emulator::WheelModuleEmulator emu1(*port1, c1), emu2(*port2, c2);
  std::atomic<bool> stop{false};
  std::thread t1([&] { emu1.run(clock, stop); });
  std::thread t2([&] { emu2.run(clock, stop); });

  DriverConfig cfg;
  cfg.tpdo_deadline = std::chrono::milliseconds(5);
  cfg.heartbeat_consumer_ms = 1000;  // generous: sanitizer builds on a loaded host are slow
  WheelModuleDriver driver(*master, clock, cfg);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const auto booted = driver.boot();
  ASSERT_TRUE(booted.ok()) << booted.error().message;
  auto next = clock.now();
  for (int k = 0; k < 150; ++k) {
    driver.set_velocity(0, 600);
    driver.set_velocity(1, -600);
    (void)driver.cycle();
    next += std::chrono::milliseconds(10);
    clock.sleep_until(next);
  }
  stop.store(true);
  t1.join();
  t2.join();
  EXPECT_TRUE(driver.all_enabled());
  EXPECT_NEAR(emu1.snapshot().velocity, 600, 5);
  EXPECT_NEAR(emu2.snapshot().velocity, -600, 5);
  EXPECT_NEAR(driver.module(0).velocity, 600, 5);
  EXPECT_GT(emu1.snapshot().sync_count, 100u);
}

}  // namespace
}  // namespace amr::firmware_if
