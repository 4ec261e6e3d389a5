// WheelModuleDriver::set_disabled: the clean-shutdown path that powers the drives off.
#include <gtest/gtest.h>

#include "amr/firmware_if/emulator/virtual_wheel_rig.hpp"
#include "lockstep_bench.hpp"

namespace amr::firmware_if {
namespace {

using cia402::State;
using testing::LockstepBench;

TEST(DriverDisable, ZeroTargetAndShutdownTakeEnabledModulesToReadyToSwitchOn) {
  LockstepBench bench;
  ASSERT_EQ(bench.boot(), WheelModuleDriver::BootProgress::done);
  ASSERT_TRUE(bench.enable());
  bench.driver->set_velocity(0, 300);
  bench.driver->set_velocity(1, -300);
  bench.cycles(50);
  ASSERT_GT(bench.emulators[0]->snapshot().velocity, 100.0);
  EXPECT_FALSE(bench.driver->all_disabled());

  bench.driver->set_disabled(true);
  bench.cycles(5);
  EXPECT_TRUE(bench.driver->all_disabled());
  for (const auto& e : bench.emulators) {
    const auto s = e->snapshot();
    EXPECT_EQ(s.state, State::ready_to_switch_on);
    EXPECT_EQ(s.target_velocity, 0);
  }
  // A velocity command while disabled is not sent.
  bench.driver->set_velocity(0, 500);
  bench.cycles(5);
  EXPECT_EQ(bench.emulators[0]->snapshot().target_velocity, 0);
  EXPECT_EQ(bench.emulators[0]->snapshot().state, State::ready_to_switch_on);

  bench.driver->set_disabled(false);
  EXPECT_TRUE(bench.enable()) << "re-enabled as at boot";
}

// Quick stop active has no "shutdown" transition: disable voltage (-> switch on disabled),
// then shutdown (-> ready to switch on), the same resting state as from operation enabled.
TEST(DriverDisable, QuickStopActiveModulesAreSwitchedOffThroughDisableVoltage) {
  LockstepBench bench;
  ASSERT_EQ(bench.boot(), WheelModuleDriver::BootProgress::done);
  ASSERT_TRUE(bench.enable());
  bench.driver->quick_stop(true);
  bench.cycles(5);
  ASSERT_EQ(bench.emulators[0]->snapshot().state, State::quick_stop_active);
  EXPECT_FALSE(bench.driver->all_disabled());
  bench.driver->set_disabled(true);
  (void)bench.cycle();
  EXPECT_EQ(bench.emulators[0]->snapshot().state, State::switch_on_disabled);
  bench.cycles(5);
  EXPECT_TRUE(bench.driver->all_disabled());
  EXPECT_EQ(bench.emulators[0]->snapshot().state, State::ready_to_switch_on);
}

TEST(VirtualWheelRig, TheRealDriverBootsItsModulesInLockstep) {
  core::SimClock clock;
  config::CanConfig can;
  can.left_node_id = 3;
  can.right_node_id = 4;
  config::WheelsConfig wheels;
  wheels.velocity_unit = "0.1rpm";
  emulator::VirtualWheelRig rig(can, wheels, clock);
  EXPECT_DOUBLE_EQ(emulator::counts_per_s_per_velocity_unit(wheels),
                   wheels.encoder_counts_per_rev / 600.0);
  for (std::size_t i = 0; i < 2; ++i) {
    rig.module(i).power_on(clock.now());
  }
  WheelModuleDriver driver(rig.master_port(), clock, DriverConfig::from_config(can));
  auto p = WheelModuleDriver::BootProgress::in_progress;
  for (int t = 0; t < 10000 && p == WheelModuleDriver::BootProgress::in_progress; ++t) {
    clock.advance(std::chrono::milliseconds(1));
    rig.step(clock.now());
    p = driver.poll_boot(clock.now());
  }
  ASSERT_EQ(p, WheelModuleDriver::BootProgress::done) << driver.boot_error().message;
  EXPECT_EQ(rig.snapshot(0).nmt, canopen::NmtState::operational);
  EXPECT_EQ(rig.module(1).node_id(), 4);
  EXPECT_NE(emulator::describe(rig).find("left 402="), std::string::npos);
}

}  // namespace
}  // namespace amr::firmware_if
