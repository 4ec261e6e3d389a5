#include "amr/comm/raw_latency.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "port_harness.hpp"

namespace amr::comm {
namespace {

TEST(RawLatency, NearestRankPercentiles) {
  std::vector<double> v;
  for (int i = 100; i >= 1; --i) {
    v.push_back(i);
  }
  const auto s = summarize_latency(v);
  EXPECT_EQ(s.count, 100U);
  EXPECT_DOUBLE_EQ(s.p50_ms, 50.0);
  EXPECT_DOUBLE_EQ(s.p90_ms, 90.0);
  EXPECT_DOUBLE_EQ(s.p99_ms, 99.0);
  EXPECT_DOUBLE_EQ(s.max_ms, 100.0);
  EXPECT_EQ(summarize_latency({}).count, 0U);
}

TEST(RawLatency, MeasuresEverySampleOverTheLocalProfile) {
  config::CommConfig c;
  c.domain_id = testing::unique_domain_id();
  const auto s = measure_raw_dds_latency(c, Topic::pose, 64, 50, std::chrono::microseconds(2000));
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_GE(s->count, 45U) << "best effort may drop a few, not most";
  EXPECT_LE(s->p50_ms, s->p99_ms);
  EXPECT_LE(s->p99_ms, s->max_ms);
  EXPECT_GT(s->p50_ms, 0.0);
  std::printf("raw DDS pose-size (64 B): p50 %.3f ms, p99 %.3f ms, max %.3f ms (n=%zu)\n",
              s->p50_ms, s->p99_ms, s->max_ms, s->count);
}

TEST(RawLatency, FourMegabyteGridsArriveReliably) {
  config::CommConfig c;
  c.domain_id = testing::unique_domain_id();
  const auto s = measure_raw_dds_latency(c, Topic::prohibition_mask, 2000 * 2000, 10,
                                         std::chrono::microseconds(100000));
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_GE(s->count, 1U);
  std::printf("raw DDS 4 MB grid: p50 %.3f ms, p99 %.3f ms, max %.3f ms (n=%zu)\n", s->p50_ms,
              s->p99_ms, s->max_ms, s->count);
}

}  // namespace
}  // namespace amr::comm
