#pragma once

#include <array>
#include <cstdint>

namespace amr::control {

/// Distribution summary of a duration series [us].
struct DurationSummary {
  double min_us = 0.0;
  double mean_us = 0.0;
  double p50_us = 0.0;
  double p99_us = 0.0;
  double p999_us = 0.0;
  double max_us = 0.0;
};

/// Histogram of durations with fixed memory: 1 us bins below 1 ms, 100 us bins below 100 ms,
/// one overflow bin (exact min / max / mean are kept beside it). Percentiles resolve to the
/// bin's upper edge, so they never under-report.
///
/// add() is real-time safe (no allocation, no lock); it is single-writer.
class DurationHistogram {
 public:
  void add(std::int64_t duration_ns) noexcept;
  void reset() noexcept;
  std::uint64_t count() const noexcept { return count_; }
  /// q in [0, 1]. O(bins): call it off the hot path or rarely.
  double percentile_us(double q) const noexcept;
  DurationSummary summary() const noexcept;

 private:
  static constexpr std::size_t kFineBins = 1000;   // 0..999 us
  static constexpr std::size_t kCoarseBins = 990;  // 1.0..99.9 ms in 100 us steps
  static constexpr std::size_t kBins = kFineBins + kCoarseBins + 1;
  static std::size_t bin_of(std::int64_t duration_ns) noexcept;
  static double upper_edge_us(std::size_t bin) noexcept;

  std::array<std::uint32_t, kBins> bins_{};
  std::uint64_t count_ = 0;
  std::int64_t min_ns_ = 0;
  std::int64_t max_ns_ = 0;
  double sum_ns_ = 0.0;
};

/// What the control loop publishes about its own timing.
struct LoopTimingStats {
  std::uint64_t cycles = 0;
  std::uint64_t overruns = 0;      ///< deadlines missed (those cycles were skipped)
  DurationSummary wake_latency{};  ///< actual wake-up minus scheduled deadline
  DurationSummary period{};        ///< time between consecutive cycle starts
  DurationSummary execution{};     ///< time spent in the loop body
};

}  // namespace amr::control
