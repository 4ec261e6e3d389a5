#include "amr/localization/pose_histogram.hpp"

#include <gtest/gtest.h>

#include "amr/core/angles.hpp"

namespace amr::localization {
namespace {

TEST(PoseHistogram, BinsAreHalfMetreByTenDegrees) {
  PoseHistogram h(100);
  const auto a = h.insert({0.1, 0.1, 0.01});
  EXPECT_EQ(h.insert({0.4, 0.49, 0.1}), a);  // same bin
  EXPECT_NE(h.insert({0.6, 0.1, 0.01}), a);  // next x bin
  EXPECT_NE(h.insert({0.1, 0.1, core::deg_to_rad(11.0)}), a);
  EXPECT_NE(h.insert({-0.1, 0.1, 0.01}), a);  // negative side floors away from zero
  EXPECT_EQ(h.bin_count(), 4U);
  h.clear();
  EXPECT_EQ(h.bin_count(), 0U);
  EXPECT_EQ(h.insert({0.1, 0.1, 0.01}), a);
}

TEST(PoseHistogram, ClustersAreConnectedBinsAndYawWraps) {
  PoseHistogram h(100);
  const auto a = h.insert({0.1, 0.1, 0.0});
  const auto b = h.insert({0.6, 0.6, core::deg_to_rad(12.0)});  // corner neighbour of a
  const auto c = h.insert({5.0, 5.0, 0.0});                     // far away
  // Headings just either side of +-pi are neighbours through the wrap.
  const auto d = h.insert({9.1, 9.1, core::kPi - 0.01});
  const auto e = h.insert({9.1, 9.1, -core::kPi + 0.01});
  EXPECT_EQ(h.label_clusters(), 3U);
  EXPECT_EQ(h.cluster_of(a), h.cluster_of(b));
  EXPECT_NE(h.cluster_of(a), h.cluster_of(c));
  EXPECT_EQ(h.cluster_of(d), h.cluster_of(e));
  EXPECT_NE(h.cluster_of(c), h.cluster_of(d));
}

TEST(PoseHistogram, AFullTableRefusesNewBinsInsteadOfOverrunning) {
  PoseHistogram h(4);  // capacity 16 slots: at most 15 bins
  std::size_t refused = 0;
  for (int i = 0; i < 40; ++i) {
    if (h.insert({static_cast<double>(i), 0.0, 0.0}) == PoseHistogram::kNone) {
      ++refused;
    }
  }
  EXPECT_EQ(h.bin_count(), 15U);
  EXPECT_EQ(refused, 25U);
  EXPECT_EQ(h.label_clusters(), 15U);
}

TEST(KldSampleLimit, GrowsWithTheBinsAndStaysWithinTheLimits) {
  EXPECT_EQ(kld_sample_limit(0, 0.05, 0.99, 500, 2000), 500);
  EXPECT_EQ(kld_sample_limit(1, 0.05, 0.99, 500, 2000), 500);
  int previous = 0;
  for (std::size_t k = 2; k < 400; ++k) {
    const int n = kld_sample_limit(k, 0.05, 0.99, 1, 1000000);
    EXPECT_GE(n, previous);
    previous = n;
  }
  // nav2's formula at k = 100: (k-1)/(2 err) * (1 - 2/(9(k-1)) + sqrt(2/(9(k-1))) z)^3.
  const double k = 99.0;
  const double b = 2.0 / (9.0 * k);
  const double x = 1.0 - b + std::sqrt(b) * 0.99;
  EXPECT_EQ(kld_sample_limit(100, 0.05, 0.99, 1, 1000000),
            static_cast<int>(std::ceil(k / 0.1 * x * x * x)));
  EXPECT_EQ(kld_sample_limit(100000, 0.05, 0.99, 500, 2000), 2000);
}

}  // namespace
}  // namespace amr::localization
