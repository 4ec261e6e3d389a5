#include "amr/control/drive_controller.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "drive_rig.hpp"

namespace amr::control {
namespace {

using firmware_if::emulator::InjectedFault;
using testing::DriveRig;

// Wheel travel of the true motion, from the emulated encoders (not the driver's view).
double true_distance_m(DriveRig& rig, std::int32_t left0, std::int32_t right0) {
  const DiffDrive dd(DriveRig::wheels());
  const double l =
      dd.config().radius_m *
      dd.counts_to_wheel_rad(rig.bench.emulators[0]->snapshot().position_counts - left0);
  const double r =
      -dd.config().radius_m *
      dd.counts_to_wheel_rad(rig.bench.emulators[1]->snapshot().position_counts - right0);
  return 0.5 * (l + r);
}

// 0x6084 = 3000 rpm/s at the motor, as the driver configures it, at the wheel rim [m/s^2].
double module_decel_m_s2() {
  return 3000.0 / 60.0 * 2.0 * M_PI / DriveRig::wheels().gear_ratio * DriveRig::wheels().radius_m;
}

void drive_to_half_a_metre_per_second(DriveRig& rig) {
  ASSERT_TRUE(rig.boot());
  for (int i = 0; i < 150; ++i) {
    rig.command(0.5, 0.0);
    rig.cycle();
  }
  ASSERT_EQ(rig.controller.outputs().state, SafetyState::driving);
  ASSERT_NEAR(rig.controller.outputs().odometry.velocity.v, 0.5, 0.02);
}

TEST(DriveController, BootsDrivesAndIntegratesOdometry) {
  DriveRig rig;
  drive_to_half_a_metre_per_second(rig);
  const double x0 = rig.controller.outputs().odometry.pose.x;
  for (int i = 0; i < 200; ++i) {
    rig.command(0.5, 0.0);
    rig.cycle();
  }
  EXPECT_NEAR(rig.controller.outputs().odometry.pose.x - x0, 1.0, 0.01);  // 2 s at 0.5 m/s
  EXPECT_NEAR(rig.controller.outputs().odometry.pose.y, 0.0, 1e-3);
  EXPECT_EQ(rig.controller.outputs().bus, firmware_if::CycleStatus::ok);
}

// 5 % of the frames the driver should hear are lost (the HIL fault campaign's CAN loss row
// saw the odometry read 0.75 m/s at 0.3 there): the speed stays the true one on every cycle,
// and the distance too. The miss limit is out of the way; the supervisor's stop is tested
// in test_safety_supervisor and in the HIL row.
TEST(DriveController, OdometryIgnoresCyclesThatMissedATpdo) {
  config::ControlConfig c = DriveRig::control();
  c.tpdo_miss_limit = 1000;
  DriveRig rig(c);
  drive_to_half_a_metre_per_second(rig);
  rig.bench.driver_port->set_loss_rate(0.05);
  const double x0 = rig.controller.outputs().odometry.pose.x;
  const std::int32_t left0 = rig.bench.emulators[0]->snapshot().position_counts;
  const std::int32_t right0 = rig.bench.emulators[1]->snapshot().position_counts;
  int degraded = 0;
  double worst_v = 0.0, worst_w = 0.0;
  for (int i = 0; i < 400; ++i) {
    rig.command(0.5, 0.0);
    rig.cycle();
    const auto out = rig.controller.outputs();
    degraded += out.bus == firmware_if::CycleStatus::degraded ? 1 : 0;
    worst_v = std::max(worst_v, std::abs(out.odometry.velocity.v - 0.5));
    worst_w = std::max(worst_w, std::abs(out.odometry.velocity.w));
  }
  EXPECT_GT(degraded, 10) << "the loss did not bite";
  EXPECT_LT(worst_v, 0.03) << "odometry speed off by " << worst_v << " m/s";
  EXPECT_LT(worst_w, 0.05) << "odometry turn rate " << worst_w << " rad/s on a straight line";
  // Up to one missed cycle's travel not yet integrated at the end.
  EXPECT_NEAR(rig.controller.outputs().odometry.pose.x - x0, true_distance_m(rig, left0, right0),
              0.5 * 0.01 * 4);
}

TEST(DriveController, StaleCommandStopsAtTheDecelerationLimitAndIsNotAFault) {
  DriveRig rig;
  drive_to_half_a_metre_per_second(rig);
  const auto l0 = rig.bench.emulators[0]->snapshot().position_counts;
  const auto r0 = rig.bench.emulators[1]->snapshot().position_counts;
  rig.cycles(300);  // no command for 3 s: stale after 0.5 s
  const auto out = rig.controller.outputs();
  EXPECT_EQ(out.state, SafetyState::ready);
  EXPECT_NEAR(out.odometry.velocity.v, 0.0, 1e-3);
  // 0.5 s at 0.5 m/s before the timeout, then v^2 / (2 decel) = 0.0833 m, plus the modules'
  // own lag (first-order 20 ms) and one cycle of command latency.
  const double distance = true_distance_m(rig, l0, r0);
  EXPECT_GT(distance, 0.25 + 0.08);
  // The slower of our limit and the module's own profile deceleration governs.
  const double decel = std::min(DriveRig::control().decel_lim_x, module_decel_m_s2());
  EXPECT_LT(distance, 0.25 + 0.5 * 0.5 / (2 * decel) + 0.5 * 0.04);
}

TEST(DriveController, ModuleFaultZeroesBothWheelsWithinOneCycleAndRecoversOnRequest) {
  DriveRig rig;
  drive_to_half_a_metre_per_second(rig);
  const auto l0 = rig.bench.emulators[0]->snapshot().position_counts;
  const auto r0 = rig.bench.emulators[1]->snapshot().position_counts;
  rig.bench.emulators[0]->inject_fault(InjectedFault::over_current);
  int cycles_to_zero = 0;
  for (; cycles_to_zero < 10; ++cycles_to_zero) {
    rig.command(0.5, 0.0);
    rig.cycle();
    if (rig.bench.driver->module(1).commanded_velocity == 0 &&
        rig.controller.outputs().mode == DriveMode::zero_now) {
      break;
    }
  }
  EXPECT_LE(cycles_to_zero, 1);  // the EMCY arrives in one cycle, zero goes out in the next
  EXPECT_EQ(rig.controller.outputs().reason, StopReason::module_fault);
  for (int i = 0; i < 100; ++i) {
    rig.command(0.5, 0.0);
    rig.cycle();
  }
  EXPECT_EQ(rig.controller.outputs().state, SafetyState::fault);
  // The healthy module stops at its profile deceleration (0x6084 = 3000 rpm/s at the motor).
  EXPECT_LT(std::abs(true_distance_m(rig, l0, r0)),
            0.5 * 0.5 / (2 * module_decel_m_s2()) + 0.5 * 0.04);

  // Never automatic: commands alone do not leave the fault state.
  EXPECT_EQ(rig.controller.outputs().mode, DriveMode::zero_now);
  rig.controller.request_recovery();
  for (int i = 0; i < 50; ++i) {
    rig.command(0.2, 0.0);
    rig.cycle();
  }
  EXPECT_EQ(rig.controller.outputs().state, SafetyState::driving);
  EXPECT_EQ(rig.controller.outputs().reason, StopReason::none);
}

TEST(DriveController, EstopQuickStops) {
  DriveRig rig;
  drive_to_half_a_metre_per_second(rig);
  rig.controller.set_estop(true);
  rig.command(0.5, 0.0);
  rig.cycle();
  EXPECT_EQ(rig.controller.outputs().mode, DriveMode::quick_stop);
  EXPECT_EQ(rig.controller.outputs().reason, StopReason::estop);
  rig.cycles(100);
  EXPECT_NEAR(rig.bench.emulators[0]->snapshot().velocity, 0.0, 1.0);
  EXPECT_EQ(rig.controller.outputs().state, SafetyState::fault);
}

TEST(DriveController, EstopReleasedAndRecoveredDrivesAgain) {
  DriveRig rig;
  drive_to_half_a_metre_per_second(rig);
  rig.controller.set_estop(true);
  for (int i = 0; i < 100; ++i) {
    rig.command(0.5, 0.0);
    rig.cycle();
  }
  ASSERT_EQ(rig.controller.outputs().state, SafetyState::fault);
  // A recovery requested while the e-stop is held is refused, and not replayed on release.
  rig.controller.request_recovery();
  rig.cycles(5);
  rig.controller.set_estop(false);
  for (int i = 0; i < 100; ++i) {
    rig.command(0.2, 0.0);
    rig.cycle();
  }
  ASSERT_EQ(rig.controller.outputs().state, SafetyState::fault);
  rig.controller.request_recovery();
  for (int i = 0; i < 100; ++i) {
    rig.command(0.2, 0.0);
    rig.cycle();
  }
  EXPECT_EQ(rig.controller.outputs().state, SafetyState::driving);
  EXPECT_EQ(rig.bench.emulators[0]->snapshot().state,
            firmware_if::cia402::State::operation_enabled);
}

TEST(DriveController, UnpluggedModuleIsDetectedAndTheOtherWheelStopped) {
  DriveRig rig;
  drive_to_half_a_metre_per_second(rig);
  rig.emulators_running = false;  // both stop answering (cable pulled)
  int cycles = 0;
  for (; cycles < 100 && rig.controller.outputs().reason != StopReason::module_lost &&
         rig.controller.outputs().reason != StopReason::tpdo_missing;
       ++cycles) {
    rig.command(0.5, 0.0);
    rig.cycle();
  }
  // TPDOs stop at once: tpdo_miss_limit (3) cycles; a heartbeat loss would take 3 x 100 ms.
  EXPECT_LE(cycles, 3 * 10 + 1);
  EXPECT_EQ(rig.controller.outputs().mode, DriveMode::zero_now);
  rig.cycle();  // the zero staged by the detecting cycle goes out with the next SYNC
  EXPECT_EQ(rig.bench.driver->module(0).commanded_velocity, 0);
  EXPECT_EQ(rig.bench.driver->module(1).commanded_velocity, 0);
}

}  // namespace
}  // namespace amr::control
