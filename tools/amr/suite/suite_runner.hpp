#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "amr/sim/fleet_suite.hpp"
#include "name_filter.hpp"

namespace amr::tools {

struct SuiteOptions {
  std::filesystem::path out_dir;       ///< suite.json, suite.txt, mosaic.png, <scenario>/
  std::filesystem::path list;          ///< the suite list (config/suite/fleet_suite.yaml)
  std::filesystem::path robot_config;  ///< robot.yaml every scenario runs with
  std::filesystem::path cache_dir;     ///< single-robot times, keyed by scenario and binary
  int jobs = 1;                        ///< `amr sim` processes at once
  std::optional<NameFilter> filter;    ///< only scenarios whose name matches (search)
  /// Run nothing: score what out_dir already holds (an interrupted or earlier run), single-
  /// robot times from out_dir/<name>/alone/<robot>/metrics.json.
  bool score_only = false;
  std::function<void(const std::string&)> progress;
};

/// Generates every scenario of the list into out_dir/<name>/scenario/, runs it in lockstep
/// (`amr sim`, one process per run, `jobs` at a time, so a run is the same whatever the jobs),
/// runs each robot alone in the same world (cached), and writes suite.json, suite.txt and
/// mosaic.png. Returns the results in list order; an error only when nothing could be
/// started (bad list, out_dir not writable).
core::Result<std::vector<sim::SuiteResult>> run_suite(const SuiteOptions& options);

}  // namespace amr::tools
