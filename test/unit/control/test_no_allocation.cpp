// Proves the control-loop building blocks allocate nothing per cycle (operator new counted).
#include <gtest/gtest.h>

#include "amr/test_support/alloc_counter.hpp"

#include "amr/control/odometry.hpp"
#include "amr/control/safety_supervisor.hpp"
#include "amr/control/timing_stats.hpp"
#include "amr/control/twist_limiter.hpp"
#include "amr/core/seqlock.hpp"

namespace amr::control {
namespace {

TEST(ControlBlocks, TenThousandCyclesAllocateNothing) {
  const config::WheelsConfig wheels;
  const config::ControlConfig control;
  const DiffDrive drive(wheels);
  Odometry odom(drive);
  TwistLimiter limiter(control);
  SafetySupervisor supervisor(control.tpdo_miss_limit);
  DurationHistogram histogram;
  core::SeqLock<OdometryState> odom_out;
  core::SeqLock<core::Twist2> command_in;
  command_in.write({0.4, 0.2});

  const test_support::AllocationCounter counter;
  std::int32_t left = 0;
  std::int32_t right = 0;
  for (int cycle = 0; cycle < 10'000; ++cycle) {
    SafetyInputs in;
    in.drive_booted = true;
    in.stopped = cycle == 0;
    in.command_nonzero = true;
    const DriveMode mode = supervisor.update(in);
    const core::Twist2 twist =
        mode == DriveMode::drive ? limiter.step(command_in.read(), 0.01) : limiter.stop_step(0.01);
    const auto wheel_speeds = drive.saturate(drive.to_wheels(twist));
    left += drive.to_module_velocity(wheel_speeds.left_rad_s, false) / 10;
    right += drive.to_module_velocity(wheel_speeds.right_rad_s, true) / 10;
    odom.update(left, right, 0.01);
    odom_out.write(odom.state());
    histogram.add(cycle * 10);
  }
  EXPECT_EQ(counter.count(), 0U);
  EXPECT_GT(odom_out.read().updates, 9000U);
}

}  // namespace
}  // namespace amr::control
