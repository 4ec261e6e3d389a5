#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "amr/comm/raw_latency.hpp"

// What `amr latency` writes besides its JSON: every sample, and a histogram for people.
namespace amr::tools {

/// One end-to-end sample [ms] per line under an `end_to_end_ms` header. Throws on I/O errors.
void write_csv(const std::filesystem::path& path, const std::vector<double>& samples);

/// Histogram of the samples as a PNG, the raw DDS p50 / p99 marked. Throws on I/O errors.
void write_histogram(const std::filesystem::path& path, const std::string& title,
                     const std::vector<double>& samples, const comm::LatencyStats& raw);

}  // namespace amr::tools
