#include "amr/core/clock.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace amr::core {
namespace {

using namespace std::chrono_literals;

TEST(SteadyClock, IsMonotonicAndSleepsToAnAbsoluteDeadline) {
  SteadyClock clock;
  const Nanoseconds start = clock.now();
  clock.sleep_until(start + 2ms);
  EXPECT_GE(clock.now() - start, 2ms);
}

TEST(SimClock, AdvancesOnlyWhenTold) {
  SimClock clock(10s);
  EXPECT_EQ(clock.now(), 10s);
  clock.advance(5ms);
  EXPECT_EQ(clock.now(), 10s + 5ms);
  clock.set(9s);  // never backwards
  EXPECT_EQ(clock.now(), 10s + 5ms);
  clock.set(11s);
  EXPECT_EQ(clock.now(), 11s);
}

TEST(SimClock, SleeperWakesWhenTimeIsAdvancedFromAnotherThread) {
  SimClock clock;
  Nanoseconds woke_at{-1};
  std::thread sleeper([&] {
    clock.sleep_until(100ms);
    woke_at = clock.now();
  });
  for (int i = 0; i < 20; ++i) {
    clock.advance(10ms);
  }
  sleeper.join();
  EXPECT_GE(woke_at, 100ms);
}

}  // namespace
}  // namespace amr::core
