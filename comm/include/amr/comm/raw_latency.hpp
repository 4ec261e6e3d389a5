#pragma once

#include <chrono>
#include <cstddef>
#include <vector>

#include "amr/comm/topics.hpp"
#include "amr/config/comm_config.hpp"
#include "amr/core/result.hpp"

namespace amr::comm {

/// Percentiles of one-way latency samples [ms].
struct LatencyStats {
  std::size_t count = 0;
  double p50_ms = 0.0;
  double p90_ms = 0.0;
  double p99_ms = 0.0;
  double max_ms = 0.0;
  std::vector<double> samples_ms;  ///< in arrival order
};

/// Nearest-rank percentiles of `samples_ms` (empty input: all zero).
LatencyStats summarize_latency(std::vector<double> samples_ms);

/// The raw Fast DDS floor for `amr latency`: a bare writer / reader pair (two participants in
/// this process, intra-process delivery off, the transport profile of `config`) sends `count`
/// samples of `payload_bytes` on a private topic with the QoS of `like` (durability volatile), one
/// every `interval`, and measures write() -> listener one-way latency on the steady clock. Fails
/// (timeout) when the pair does not match within 5 s or samples stop arriving.
core::Result<LatencyStats> measure_raw_dds_latency(const config::CommConfig& config, Topic like,
                                                   std::size_t payload_bytes, std::size_t count,
                                                   std::chrono::microseconds interval);

}  // namespace amr::comm
