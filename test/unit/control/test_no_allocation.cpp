// Proves the control-loop building blocks allocate nothing per cycle: operator new and malloc
// are counted for this whole binary.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "amr/control/odometry.hpp"
#include "amr/control/safety_supervisor.hpp"
#include "amr/control/timing_stats.hpp"
#include "amr/control/twist_limiter.hpp"
#include "amr/core/seqlock.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) {
    return p;
  }
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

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

  const long before = g_allocations.load();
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
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_GT(odom_out.read().updates, 9000U);
}

}  // namespace
}  // namespace amr::control
