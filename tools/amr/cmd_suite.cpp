// amr suite: the fleet suite, generated warehouse scenarios in lockstep (docs/fleet-suite.md).
#include <cstdlib>
#include <iostream>

#include "args.hpp"
#include "command_registry.hpp"
#include "suite/default_files.hpp"
#include "suite/suite_runner.hpp"

namespace amr {
namespace {

constexpr const char* kUsage =
    "usage: amr suite --out DIR [--jobs N] [--list FILE] [--filter REGEX]\n"
    "                 [--robot-config FILE] [--cache DIR] [--score-only] [--quiet]\n"
    "  Generates every scenario of the suite list (--list, default the shipped\n"
    "  config/suite/fleet_suite.yaml) with `amr scenario generate`, runs each in lockstep\n"
    "  (`amr sim`, N processes at a time, default 1) and each robot alone in the same world,\n"
    "  and writes DIR/suite.json (DESIGN.md \"Fleet suite\"), DIR/suite.txt (the table printed),\n"
    "  DIR/mosaic.png (every final frame) and DIR/<scenario>/ (scenario/, metrics.json,\n"
    "  final.png, sim.log). --filter: only scenarios whose name matches REGEX. --cache: where\n"
    "  single-robot times are kept, keyed by the scenario's files and the amr binary (default\n"
    "  $XDG_CACHE_HOME/amr/fleet-suite or ~/.cache/amr/fleet-suite). --score-only: run\n"
    "  nothing, score what DIR holds (an interrupted run). Exit 0 when every\n"
    "  scenario ran (whatever its figures), 1 when one could not be generated or run.\n";

std::filesystem::path default_cache() {
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x != nullptr && *x != '\0') {
    return std::filesystem::path(x) / "amr" / "fleet-suite";
  }
  if (const char* h = std::getenv("HOME"); h != nullptr && *h != '\0') {
    return std::filesystem::path(h) / ".cache" / "amr" / "fleet-suite";
  }
  return std::filesystem::temp_directory_path() / "amr-fleet-suite";
}

int run_suite_command(std::span<const std::string> argv) {
  const tools::Args args(argv, {"out", "jobs", "list", "filter", "robot-config", "cache"},
                         {"quiet", "score-only"});
  if (!args.positional().empty()) {
    throw tools::UsageError("unexpected argument \"" + args.positional()[0] + "\"");
  }
  tools::SuiteOptions o;
  o.out_dir = args.required("out");
  const long long jobs = args.integer_or("jobs", 1);
  if (jobs < 1 || jobs > 64) {
    throw tools::UsageError("--jobs: expected 1..64");
  }
  o.jobs = static_cast<int>(jobs);
  if (const auto l = args.get("list")) {
    o.list = *l;
  } else if (const auto shipped = tools::shipped_config_file("suite/fleet_suite.yaml")) {
    o.list = *shipped;
  } else {
    throw tools::UsageError("--list: required (no shipped config/suite/fleet_suite.yaml found)");
  }
  if (const auto c = args.get("robot-config")) {
    o.robot_config = *c;
  } else if (const auto shipped = tools::shipped_config_file("robot.yaml")) {
    o.robot_config = *shipped;
  } else {
    throw tools::UsageError("--robot-config: required (no shipped config/robot.yaml found)");
  }
  o.cache_dir = args.get_or("cache", default_cache().string());
  o.score_only = args.flag("score-only");
  if (const auto f = args.get("filter")) {
    try {
      o.filter.emplace(*f);
    } catch (const std::invalid_argument& e) {
      throw tools::UsageError("--filter: not a regular expression: " + std::string(e.what()));
    }
  }
  if (!args.flag("quiet")) {
    o.progress = [](const std::string& line) { std::cerr << "amr suite: " << line << "\n"; };
  }
  auto results = tools::run_suite(o);
  if (!results) {
    std::cerr << "amr suite: " << results.error().message << "\n";
    return 1;
  }
  std::cout << sim::suite_table(*results);
  std::cout << "wrote " << (o.out_dir / "suite.json").string() << ", "
            << (o.out_dir / "mosaic.png").string() << "\n";
  for (const auto& r : *results) {
    if (!r.ran) {
      return 1;
    }
  }
  return 0;
}

}  // namespace
}  // namespace amr

AMR_REGISTER_COMMAND(suite, "fleet suite: generated warehouse scenarios in lockstep", amr::kUsage,
                     amr::run_suite_command);
