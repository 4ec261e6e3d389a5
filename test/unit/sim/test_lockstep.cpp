#include "amr/sim/lockstep.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace amr::sim {
namespace {

using namespace std::chrono_literals;

TEST(LockstepScheduler, FiresAtPeriodMultiplesInInsertionOrder) {
  core::SimClock clock;
  LockstepScheduler scheduler(clock);
  // (task, time in ms): a string log trips a GCC 12 -Wrestrict false positive.
  std::vector<std::pair<char, long>> log;
  scheduler.add("control", 10ms,
                [&](core::Nanoseconds t) { log.emplace_back('c', t.count() / 1'000'000); });
  scheduler.add("lidar", 25ms,
                [&](core::Nanoseconds t) { log.emplace_back('l', t.count() / 1'000'000); });
  scheduler.run_until(50ms);
  const std::vector<std::pair<char, long>> expected{{'c', 0},  {'l', 0},  {'c', 10},
                                                    {'c', 20}, {'l', 25}, {'c', 30},
                                                    {'c', 40}, {'c', 50}, {'l', 50}};
  EXPECT_EQ(log, expected);
  EXPECT_EQ(clock.now(), 50ms);
  EXPECT_EQ(scheduler.firings(0), 6U);
  EXPECT_EQ(scheduler.firings(1), 3U);
}

TEST(LockstepScheduler, PhaseDelaysTheFirstFiringAndBadPeriodsAreRejected) {
  core::SimClock clock;
  LockstepScheduler scheduler(clock);
  std::vector<long> times;
  scheduler.add(
      "planner", 100ms, [&](core::Nanoseconds t) { times.push_back(t.count() / 1'000'000); }, 5ms);
  scheduler.run_until(250ms);
  EXPECT_EQ(times, (std::vector<long>{5, 105, 205}));
  EXPECT_THROW(scheduler.add("bad", 0ms, [](core::Nanoseconds) {}), std::invalid_argument);
}

TEST(LockstepScheduler, SameSetUpSameSequence) {
  auto run = [] {
    core::SimClock clock;
    LockstepScheduler scheduler(clock);
    std::vector<long> trace;
    scheduler.add("a", 7ms, [&](core::Nanoseconds t) { trace.push_back(t.count()); });
    scheduler.add("b", 3ms, [&](core::Nanoseconds t) { trace.push_back(-t.count()); });
    scheduler.run_until(1s);
    return trace;
  };
  EXPECT_EQ(run(), run());
}

}  // namespace
}  // namespace amr::sim
