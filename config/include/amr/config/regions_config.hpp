#pragma once

#include <filesystem>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "amr/core/region.hpp"

namespace amr::config {

class IssueSink;

/// Reads a region list: `- {id: narrow, polygon: [[x, y], ...], margin: 0.5,
/// wait_points: [[x, y], ...]}` (DESIGN.md, scenario file). The list may be the whole file or
/// the value of a `regions:` key. A missing margin is `default_margin_m`. Problems (missing id,
/// duplicate id, fewer than 3 vertices spanning an area, non-numeric coordinates, negative
/// margin, unknown keys) go to `sink` with the key path `regions[i].field`.
std::vector<core::Region> read_regions(const YAML::Node& list, double default_margin_m,
                                       IssueSink& sink, const std::string& key_path = "regions");

/// Loads a region file. Throws ConfigError listing every problem.
std::vector<core::Region> load_regions_file(const std::filesystem::path& path,
                                            double default_margin_m);

}  // namespace amr::config
