#include "amr/control/safety_supervisor.hpp"

#include <gtest/gtest.h>

namespace amr::control {
namespace {

SafetyInputs booted() {
  SafetyInputs in;
  in.drive_booted = true;
  in.stopped = true;
  return in;
}

SafetySupervisor ready_supervisor() {
  SafetySupervisor s(3);
  s.update(booted());
  return s;
}

TEST(SafetySupervisor, BootsToReadyThenDrives) {
  SafetySupervisor s(3);
  SafetyInputs in;
  EXPECT_EQ(s.update(in), DriveMode::disabled);
  EXPECT_EQ(s.state(), SafetyState::booting);
  EXPECT_EQ(s.update(booted()), DriveMode::drive);
  EXPECT_EQ(s.state(), SafetyState::ready);
  in = booted();
  in.command_nonzero = true;
  EXPECT_EQ(s.update(in), DriveMode::drive);
  EXPECT_EQ(s.state(), SafetyState::driving);
}

TEST(SafetySupervisor, BootFailureIsAFault) {
  SafetySupervisor s(3);
  SafetyInputs in;
  in.boot_failed = true;
  EXPECT_EQ(s.update(in), DriveMode::disabled);
  EXPECT_EQ(s.state(), SafetyState::fault);
  EXPECT_EQ(s.reason(), StopReason::boot_failed);
}

struct FaultCase {
  const char* name;
  void (*inject)(SafetyInputs&);
  StopReason reason;
};

class SupervisorFault : public ::testing::TestWithParam<FaultCase> {};

TEST_P(SupervisorFault, ZeroesBothWheelsAtOnceThenLatchesUntilRecovery) {
  auto s = ready_supervisor();
  SafetyInputs moving = booted();
  moving.command_nonzero = true;
  moving.stopped = false;
  s.update(moving);
  ASSERT_EQ(s.state(), SafetyState::driving);

  SafetyInputs faulty = moving;
  GetParam().inject(faulty);
  EXPECT_EQ(s.update(faulty), DriveMode::zero_now);  // within the same cycle
  EXPECT_EQ(s.state(), SafetyState::stopping);
  EXPECT_EQ(s.reason(), GetParam().reason);

  faulty.stopped = true;
  EXPECT_EQ(s.update(faulty), DriveMode::zero_now);
  EXPECT_EQ(s.state(), SafetyState::fault);

  // Recovery requested while the fault is still present: refused.
  s.request_recovery();
  EXPECT_EQ(s.update(faulty), DriveMode::zero_now);
  EXPECT_EQ(s.state(), SafetyState::fault);

  // Fault gone but no request: stays latched (never automatic).
  SafetyInputs clear = booted();
  clear.command_nonzero = true;
  EXPECT_EQ(s.update(clear), DriveMode::zero_now);
  EXPECT_EQ(s.state(), SafetyState::fault);

  s.request_recovery();
  EXPECT_EQ(s.update(clear), DriveMode::drive);
  EXPECT_EQ(s.state(), SafetyState::ready);
  EXPECT_EQ(s.reason(), StopReason::none);
}

INSTANTIATE_TEST_SUITE_P(
    Faults, SupervisorFault,
    ::testing::Values(
        FaultCase{"module_fault", [](SafetyInputs& in) { in.module_fault = true; },
                  StopReason::module_fault},
        FaultCase{"module_lost", [](SafetyInputs& in) { in.module_lost = true; },
                  StopReason::module_lost},
        FaultCase{"bus_off", [](SafetyInputs& in) { in.bus_off = true; }, StopReason::bus_off},
        FaultCase{"tpdo_missing", [](SafetyInputs& in) { in.tpdo_missing_cycles = 3; },
                  StopReason::tpdo_missing}),
    [](const auto& test_info) { return std::string(test_info.param.name); });

TEST(SafetySupervisor, TpdoMissesBelowTheLimitAreTolerated) {
  auto s = ready_supervisor();
  SafetyInputs in = booted();
  in.tpdo_missing_cycles = 2;
  EXPECT_EQ(s.update(in), DriveMode::drive);
}

TEST(SafetySupervisor, StaleCommandRampsDownAndAFreshCommandResumes) {
  auto s = ready_supervisor();
  SafetyInputs in = booted();
  in.command_nonzero = true;
  in.stopped = false;
  s.update(in);
  in.command_stale = true;
  EXPECT_EQ(s.update(in), DriveMode::ramp_to_zero);
  EXPECT_EQ(s.state(), SafetyState::stopping);
  EXPECT_EQ(s.reason(), StopReason::stale_command);
  in.stopped = true;
  EXPECT_EQ(s.update(in), DriveMode::ramp_to_zero);
  EXPECT_EQ(s.state(), SafetyState::ready);  // not a fault
  in.command_stale = false;
  in.stopped = false;
  EXPECT_EQ(s.update(in), DriveMode::drive);
  EXPECT_EQ(s.state(), SafetyState::driving);
}

TEST(SafetySupervisor, EstopQuickStopsAndNeedsRecoveryAfterRelease) {
  auto s = ready_supervisor();
  SafetyInputs in = booted();
  in.command_nonzero = true;
  in.stopped = false;
  s.update(in);
  in.estop = true;
  EXPECT_EQ(s.update(in), DriveMode::quick_stop);
  EXPECT_EQ(s.reason(), StopReason::estop);
  in.stopped = true;
  EXPECT_EQ(s.update(in), DriveMode::quick_stop);
  EXPECT_EQ(s.state(), SafetyState::fault);
  in.estop = false;
  EXPECT_EQ(s.update(in), DriveMode::quick_stop);  // released, but not recovered
  s.request_recovery();
  EXPECT_EQ(s.update(in), DriveMode::drive);
}

TEST(SafetySupervisor, EstopWinsOverEveryOtherCause) {
  auto s = ready_supervisor();
  SafetyInputs in = booted();
  in.module_fault = true;
  in.bus_off = true;
  in.estop = true;
  EXPECT_EQ(s.update(in), DriveMode::quick_stop);
  EXPECT_EQ(s.reason(), StopReason::estop);
  EXPECT_EQ(to_string(s.reason()), "emergency stop");
}

}  // namespace
}  // namespace amr::control
