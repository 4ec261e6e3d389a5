#include "amr/control/timing_stats.hpp"

#include <algorithm>
#include <cmath>

namespace amr::control {

std::size_t DurationHistogram::bin_of(std::int64_t duration_ns) noexcept {
  const std::int64_t us = std::max<std::int64_t>(duration_ns, 0) / 1000;
  if (us < static_cast<std::int64_t>(kFineBins)) {
    return static_cast<std::size_t>(us);
  }
  const std::int64_t coarse = (us - static_cast<std::int64_t>(kFineBins)) / 100;
  if (coarse < static_cast<std::int64_t>(kCoarseBins)) {
    return kFineBins + static_cast<std::size_t>(coarse);
  }
  return kBins - 1;
}

double DurationHistogram::upper_edge_us(std::size_t bin) noexcept {
  if (bin < kFineBins) {
    return static_cast<double>(bin + 1);
  }
  return static_cast<double>(kFineBins) + static_cast<double>(bin - kFineBins + 1) * 100.0;
}

void DurationHistogram::add(std::int64_t duration_ns) noexcept {
  ++bins_[bin_of(duration_ns)];
  if (count_ == 0) {
    min_ns_ = max_ns_ = duration_ns;
  } else {
    min_ns_ = std::min(min_ns_, duration_ns);
    max_ns_ = std::max(max_ns_, duration_ns);
  }
  sum_ns_ += static_cast<double>(duration_ns);
  ++count_;
}

void DurationHistogram::reset() noexcept {
  *this = DurationHistogram{};
}

double DurationHistogram::percentile_us(double q) const noexcept {
  if (count_ == 0) {
    return 0.0;
  }
  const auto rank =
      static_cast<std::uint64_t>(std::ceil(std::clamp(q, 0.0, 1.0) * static_cast<double>(count_)));
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < kBins; ++b) {
    seen += bins_[b];
    if (seen >= std::max<std::uint64_t>(rank, 1)) {
      // Never report beyond the exact maximum; the overflow bin has no upper edge of its own.
      const double max_us = static_cast<double>(max_ns_) / 1000.0;
      return b == kBins - 1 ? max_us : std::min(upper_edge_us(b), max_us);
    }
  }
  return static_cast<double>(max_ns_) / 1000.0;
}

DurationSummary DurationHistogram::summary() const noexcept {
  if (count_ == 0) {
    return {};
  }
  return {static_cast<double>(min_ns_) / 1000.0,
          sum_ns_ / static_cast<double>(count_) / 1000.0,
          percentile_us(0.5),
          percentile_us(0.99),
          percentile_us(0.999),
          static_cast<double>(max_ns_) / 1000.0};
}

}  // namespace amr::control
