// amr scenario generate|check: warehouse scenarios from a layout or a user's site
// (docs/fleet-suite.md).
#include <iostream>

#include "amr/config/config_error.hpp"
#include "amr/sim/scenario_check.hpp"
#include "amr/sim/scenario_generator.hpp"
#include "args.hpp"
#include "command_registry.hpp"
#include "suite/default_files.hpp"

namespace amr {
namespace {

constexpr const char* kUsage =
    "usage: amr scenario generate --layout aisles|loop|junction|corridor|mixed --robots N\n"
    "                             --seed S --out DIR [--name NAME] [--robot-config FILE]\n"
    "                             [--lanes on|off] [--keep-out on|off] [--regions on|off]\n"
    "                             [--wait-points on|off]\n"
    "       amr scenario generate --site traffic.yaml --robots N --seed S --out DIR [...]\n"
    "       amr scenario check FILE\n"
    "  generate: writes DIR/scenario.yaml (the scenario file of DESIGN.md) with its map\n"
    "  (map.pgm/.yaml), prohibition mask (keepout.*), lane mask (lanes.*), regions.yaml and a\n"
    "  copy of robot.yaml (--robot-config, default the shipped config/robot.yaml), then checks\n"
    "  what it wrote: starts and goals free with clearance, starts outside regions, every goal\n"
    "  reachable under the lane rules. The same options give the same bytes. Feature options\n"
    "  override the layout's defaults. --site keeps a traffic server config's map, masks and\n"
    "  regions and generates only robots and missions (\"does my layout hold N robots?\").\n"
    "  check: the same checks on any scenario file; exit 1 listing every problem.\n";

std::optional<bool> on_off(const tools::Args& args, const std::string& name) {
  const auto v = args.get(name);
  if (!v) {
    return std::nullopt;
  }
  if (*v == "on" || *v == "yes" || *v == "true") {
    return true;
  }
  if (*v == "off" || *v == "no" || *v == "false") {
    return false;
  }
  throw tools::UsageError("--" + name + ": expected on or off, got \"" + *v + "\"");
}

int generate(const tools::Args& args) {
  sim::GeneratorOptions o;
  if (const auto site = args.get("site")) {
    if (args.get("layout")) {
      throw tools::UsageError("--layout: not with --site (the site is the layout)");
    }
    o.site = *site;
  } else {
    const std::string layout = args.required("layout");
    const auto kind = sim::parse_layout(layout);
    if (!kind) {
      throw tools::UsageError(
          "--layout: expected aisles, loop, junction, corridor or mixed, got \"" + layout + "\"");
    }
    o.layout = *kind;
  }
  const long long robots = args.integer_or("robots", -1);
  if (robots < 1 || robots > 64) {
    throw tools::UsageError("--robots: expected 1..64");
  }
  if (!args.get("seed")) {
    throw tools::UsageError("--seed: required");
  }
  const long long seed = args.integer_or("seed", 0);
  if (seed < 0) {
    throw tools::UsageError("--seed: expected an integer >= 0");
  }
  o.robots = static_cast<int>(robots);
  o.seed = static_cast<std::uint64_t>(seed);
  o.out_dir = args.required("out");
  o.name = args.get_or("name", "");
  o.features.lanes = on_off(args, "lanes");
  o.features.keep_out = on_off(args, "keep-out");
  o.features.regions = on_off(args, "regions");
  o.features.wait_points = on_off(args, "wait-points");
  if (const auto c = args.get("robot-config")) {
    o.robot_config = *c;
  } else if (const auto shipped = tools::shipped_config_file("robot.yaml")) {
    o.robot_config = *shipped;
  } else {
    throw tools::UsageError("--robot-config: required (no shipped config/robot.yaml found)");
  }
  auto g = sim::generate_scenario(o);
  if (!g) {
    std::cerr << "amr scenario: " << g.error().message << "\n";
    return 1;
  }
  std::cout << g->file.string() << "\n";
  return 0;
}

int check(const tools::Args& args) {
  if (args.positional().size() != 2) {
    throw tools::UsageError("check: expected one scenario FILE");
  }
  try {
    const auto s = sim::load_scenario(args.positional()[1]);
    if (auto st = sim::validate_scenario(s); !st) {
      std::cerr << "amr scenario: " << st.error().message << "\n";
      return 1;
    }
  } catch (const config::ConfigError& e) {
    std::cerr << "amr scenario: " << e.what() << "\n";
    return 1;
  }
  std::cout << args.positional()[1] << ": ok\n";
  return 0;
}

int run_scenario(std::span<const std::string> argv) {
  const tools::Args args(argv,
                         {"layout", "robots", "seed", "out", "site", "name", "robot-config",
                          "lanes", "keep-out", "regions", "wait-points"},
                         {});
  if (args.positional().empty()) {
    throw tools::UsageError("expected a subcommand: generate or check");
  }
  const std::string& sub = args.positional()[0];
  if (sub == "generate") {
    if (args.positional().size() != 1) {
      throw tools::UsageError("generate: unexpected argument \"" + args.positional()[1] + "\"");
    }
    return generate(args);
  }
  if (sub == "check") {
    return check(args);
  }
  throw tools::UsageError("expected a subcommand: generate or check, got \"" + sub + "\"");
}

}  // namespace
}  // namespace amr

AMR_REGISTER_COMMAND(scenario, "generate warehouse scenarios; check a scenario file", amr::kUsage,
                     amr::run_scenario);
