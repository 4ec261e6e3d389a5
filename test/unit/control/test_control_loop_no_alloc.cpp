// Proves the real control-loop body allocates nothing: 10,000 cycles of DriveController
// against the emulated wheel modules on a VirtualCanBus, counting operator new and malloc.
#include <gtest/gtest.h>

#include "amr/test_support/alloc_counter.hpp"
#include "drive_rig.hpp"

namespace amr::control {
namespace {

TEST(ControlLoopBody, TenThousandCyclesAllocateNothing) {
  testing::DriveRig rig;
  ASSERT_TRUE(rig.boot());
  rig.cycles(50);  // warm-up: reach operation enabled
  const test_support::AllocationCounter counter;
  for (int i = 0; i < 10'000; ++i) {
    rig.command(0.4, i % 200 < 100 ? 0.3 : -0.3);
    rig.cycle();
  }
  EXPECT_EQ(counter.count(), 0U);
  EXPECT_EQ(rig.controller.outputs().cycles, 10'050U);
  EXPECT_EQ(rig.controller.outputs().state, SafetyState::driving);
}

}  // namespace
}  // namespace amr::control
