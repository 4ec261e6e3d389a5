// ControlEventLog: the supervisor's and the modules' changes, recorded cycle by cycle from the
// control thread without allocating, drained by another thread.
#include "amr/control/control_event_log.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "amr/test_support/alloc_counter.hpp"
#include "drive_rig.hpp"

namespace amr::control {
namespace {

using firmware_if::emulator::InjectedFault;
using testing::DriveRig;

std::vector<ControlEvent> drain(ControlEventLog& log) {
  std::vector<ControlEvent> out;
  ControlEvent e;
  while (log.pop(e)) {
    out.push_back(e);
  }
  return out;
}

void cycle_and_observe(DriveRig& rig, ControlEventLog& log, int n, double v = 0.0) {
  for (int i = 0; i < n; ++i) {
    if (v != 0.0) {
      rig.command(v, 0.0);
    }
    rig.cycle();
    log.observe(rig.controller.outputs(), *rig.bench.driver);
  }
}

TEST(ControlEventLog, RecordsSupervisorTransitionsAndModuleFaultsInOrder) {
  DriveRig rig;
  ControlEventLog log;
  ASSERT_TRUE(rig.boot());
  cycle_and_observe(rig, log, 100, 0.4);
  rig.bench.emulators[0]->inject_fault(InjectedFault::over_current);
  cycle_and_observe(rig, log, 100, 0.4);

  std::vector<ControlEvent> supervisor;
  std::vector<ControlEvent> node1;
  for (const auto& e : drain(log)) {
    (e.kind == ControlEvent::Kind::supervisor ? supervisor : node1).push_back(e);
  }
  std::erase_if(node1, [](const ControlEvent& e) { return e.node != 1; });
  ASSERT_GE(supervisor.size(), 4u);
  // Each event is a change of state, reason or mode, and chains onto the previous one.
  for (std::size_t i = 1; i < supervisor.size(); ++i) {
    EXPECT_EQ(supervisor[i].from, supervisor[i - 1].to) << i;
    EXPECT_GT(supervisor[i].cycle, supervisor[i - 1].cycle) << i;
    EXPECT_TRUE(supervisor[i].to != supervisor[i - 1].to ||
                supervisor[i].reason != supervisor[i - 1].reason ||
                supervisor[i].mode != supervisor[i - 1].mode)
        << i;
  }
  auto find = [&](SafetyState from, SafetyState to) {
    for (std::size_t i = 0; i < supervisor.size(); ++i) {
      if (supervisor[i].from == from && supervisor[i].to == to) {
        return static_cast<long>(i);
      }
    }
    return -1L;
  };
  const long ready = find(SafetyState::booting, SafetyState::ready);
  const long driving = find(SafetyState::ready, SafetyState::driving);
  const long stopping = find(SafetyState::driving, SafetyState::stopping);
  const long fault = find(SafetyState::stopping, SafetyState::fault);
  ASSERT_GE(ready, 0);
  EXPECT_GT(driving, ready);
  EXPECT_GT(stopping, driving);
  EXPECT_GT(fault, stopping);
  EXPECT_EQ(supervisor[static_cast<std::size_t>(stopping)].reason, StopReason::module_fault);
  EXPECT_EQ(supervisor[static_cast<std::size_t>(stopping)].mode, DriveMode::zero_now);
  EXPECT_GT(supervisor[static_cast<std::size_t>(stopping)].v_m_s, 0.3);

  bool emcy_seen = false;
  for (const auto& e : node1) {
    if (e.fault == firmware_if::ModuleFault::emcy) {
      emcy_seen = true;
      EXPECT_GT(e.stamp, supervisor[static_cast<std::size_t>(driving)].stamp);
      EXPECT_NE(e.fault_name, "none");
    }
  }
  EXPECT_TRUE(emcy_seen);
  EXPECT_EQ(log.dropped(), 0u);
  EXPECT_EQ(to_string(DriveMode::quick_stop), "quick_stop");
}

TEST(ControlEventLog, AFullRingDropsNewEventsAndCountsThem) {
  DriveRig rig;
  ControlEventLog log;
  ASSERT_TRUE(rig.boot());
  cycle_and_observe(rig, log, 50);
  (void)drain(log);
  // Every e-stop toggle is at least one supervisor change; nobody reads meanwhile.
  for (std::size_t i = 0; i < 2 * ControlEventLog::kCapacity; ++i) {
    rig.controller.set_estop(i % 2 == 0);
    rig.controller.request_recovery();
    cycle_and_observe(rig, log, 3);
  }
  const auto events = drain(log);
  EXPECT_EQ(events.size(), ControlEventLog::kCapacity);
  EXPECT_GT(log.dropped(), 0u);
  ControlEvent e;
  EXPECT_FALSE(log.pop(e));
}

TEST(ControlEventLog, ObserveAllocatesNothing) {
  DriveRig rig;
  ControlEventLog log;
  ASSERT_TRUE(rig.boot());
  cycle_and_observe(rig, log, 50);
  std::uint64_t allocations = 0;
  {
    const test_support::AllocationCounter counter;
    for (int i = 0; i < 10'000; ++i) {
      if (i % 500 == 0) {
        rig.controller.set_estop(i % 1000 == 0);
        rig.controller.request_recovery();
      }
      rig.command(0.3, 0.0);
      rig.cycle();
      log.observe(rig.controller.outputs(), *rig.bench.driver);
      ControlEvent e;
      while (log.pop(e)) {
      }
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
}

TEST(ControlEventLogThreaded, ReaderSeesWholeEventsInOrderWhileTheLoopRuns) {
  DriveRig rig;
  ControlEventLog log;
  ASSERT_TRUE(rig.boot());
  std::atomic<bool> done{false};
  std::vector<ControlEvent> seen;
  std::thread reader([&] {
    ControlEvent e;
    while (!done.load(std::memory_order_acquire)) {
      while (log.pop(e)) {
        seen.push_back(e);
      }
      std::this_thread::yield();
    }
    while (log.pop(e)) {
      seen.push_back(e);
    }
  });
  for (int i = 0; i < 3000; ++i) {
    if (i % 20 == 0) {
      rig.controller.set_estop(i % 40 == 0);
      rig.controller.request_recovery();
    }
    rig.command(0.3, 0.0);
    rig.cycle();
    log.observe(rig.controller.outputs(), *rig.bench.driver);
    std::this_thread::yield();  // give the reader a chance; a drop would be counted anyway
  }
  done.store(true, std::memory_order_release);
  reader.join();
  ASSERT_GT(seen.size(), 100u);
  std::uint64_t last_cycle = 0;
  SafetyState last_to = SafetyState::booting;
  bool first = true;
  for (const auto& e : seen) {
    EXPECT_GE(e.cycle, last_cycle);
    last_cycle = e.cycle;
    if (e.kind == ControlEvent::Kind::supervisor) {
      if (!first && log.dropped() == 0) {
        EXPECT_EQ(e.from, last_to);  // nothing lost or torn between two read events
      }
      last_to = e.to;
      first = false;
    }
  }
}

}  // namespace
}  // namespace amr::control
