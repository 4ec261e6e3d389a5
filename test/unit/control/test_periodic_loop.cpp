#include "amr/control/periodic_loop.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

namespace amr::control {
namespace {

using namespace std::chrono_literals;

TEST(PeriodicLoop, RunsTheBodyAndPublishesStatistics) {
  std::atomic<int> calls{0};
  PeriodicLoop::Options options;
  options.rate_hz = 500.0;
  options.publish_every = 10;
  PeriodicLoop loop(options, [&](core::Nanoseconds) { ++calls; });
  loop.start();
  while (calls.load() < 60) {
    std::this_thread::sleep_for(1ms);
  }
  loop.stop();
  const auto stats = loop.stats();
  EXPECT_EQ(stats.cycles, static_cast<std::uint64_t>(calls.load()));
  EXPECT_GT(stats.period.mean_us, 0.0);
  EXPECT_GE(stats.period.max_us, stats.period.min_us);
  EXPECT_GE(stats.wake_latency.min_us, 0.0);
}

TEST(PeriodicLoop, OverrunsAreCountedAndSkippedNotCaughtUp) {
  std::atomic<int> calls{0};
  PeriodicLoop::Options options;
  options.rate_hz = 200.0;  // 5 ms period
  options.publish_every = 1;
  // Every cycle takes 12 ms: each misses two deadlines. A catch-up loop would run cycles
  // back to back; a skipping loop keeps starting at period boundaries.
  PeriodicLoop loop(options, [&](core::Nanoseconds) {
    ++calls;
    std::this_thread::sleep_for(12ms);
  });
  loop.start();
  while (calls.load() < 10) {
    std::this_thread::sleep_for(1ms);
  }
  loop.stop();
  const auto stats = loop.stats();
  EXPECT_GE(stats.overruns, 2 * (stats.cycles - 1));
  // Skipping keeps the start-to-start period at a whole number of periods >= 12 ms.
  EXPECT_GE(stats.period.min_us, 12'000.0);
}

TEST(PeriodicLoop, SaysOnceWhatRealTimeSettingsWereRefused) {
  PeriodicLoop::Options options;
  options.realtime.fifo_priority = 80;
  options.realtime.lock_memory = false;
  PeriodicLoop loop(options, [](core::Nanoseconds) {});
  loop.start();
  loop.stop();
  // Either granted (root with CAP_SYS_NICE) or refused with a reason: never silent.
  EXPECT_TRUE(loop.realtime().fifo || !loop.realtime_refused().empty());
}

}  // namespace
}  // namespace amr::control
