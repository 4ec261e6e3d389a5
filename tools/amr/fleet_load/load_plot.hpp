#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

#include "amr/core/result.hpp"

namespace amr::tools::fleet_load {

/// A PNG of each figure of a sweep (a list of run objects) against the robot count: ticket
/// p99, relay p99, server CPU, bytes per robot per second, matched time and server memory,
/// one panel each, the target as a dashed line, one line per profile.
core::Status write_sweep_plot(const std::filesystem::path& png, const nlohmann::json& runs);

}  // namespace amr::tools::fleet_load
