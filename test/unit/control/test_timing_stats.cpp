#include "amr/control/timing_stats.hpp"

#include <gtest/gtest.h>

namespace amr::control {
namespace {

TEST(DurationHistogram, PercentilesOfAKnownSeries) {
  DurationHistogram h;
  for (int us = 1; us <= 1000; ++us) {
    h.add(static_cast<std::int64_t>(us) * 1000 - 500);  // 0.5 .. 999.5 us
  }
  const auto s = h.summary();
  EXPECT_EQ(h.count(), 1000U);
  EXPECT_NEAR(s.min_us, 0.5, 1e-9);
  EXPECT_NEAR(s.max_us, 999.5, 1e-9);
  EXPECT_NEAR(s.mean_us, 500.0, 1e-9);
  EXPECT_NEAR(s.p50_us, 500.0, 1.0);
  EXPECT_NEAR(s.p99_us, 990.0, 1.0);
  EXPECT_GE(s.p99_us, 989.5);  // upper edge: never under-reports
}

TEST(DurationHistogram, CoarseAndOverflowRanges) {
  DurationHistogram h;
  h.add(5'000'000);    // 5 ms
  h.add(250'000'000);  // 250 ms: overflow bin
  EXPECT_NEAR(h.percentile_us(0.5), 5100.0, 1e-9);
  EXPECT_NEAR(h.percentile_us(1.0), 250'000.0, 1e-9);  // capped at the exact max
  h.reset();
  EXPECT_EQ(h.count(), 0U);
  EXPECT_EQ(h.summary().max_us, 0.0);
}

}  // namespace
}  // namespace amr::control
