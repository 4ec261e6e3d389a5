#pragma once

#include <filesystem>
#include <optional>

namespace amr::tools {

/// A file shipped in the source tree's config/ (e.g. "robot.yaml", "suite/fleet_suite.yaml"),
/// looked up where a build or checkout keeps it: beside the `amr` binary's tree
/// (build/bin/../../config), then ./config. nullopt when neither has it.
std::optional<std::filesystem::path> shipped_config_file(const std::filesystem::path& relative);

}  // namespace amr::tools
