#include "amr/sim/scenario.hpp"

#include <array>
#include <set>

#include "amr/config/regions_config.hpp"
#include "amr/config/yaml_reader.hpp"

namespace amr::sim {

namespace {

const std::vector<std::string>& known_layers() {
  static const std::vector<std::string> kLayers{"static", "obstacle", "inflation", "prohibition",
                                                "lane",   "fleet",    "region"};
  return kLayers;
}

void check_exists(config::MapReader& r, std::string_view key, const std::filesystem::path& p) {
  if (!std::filesystem::exists(p)) {
    r.report(key, "expected an existing file, got " + p.string() + " (not found)");
  }
}

std::vector<PlanStep> read_plan(const YAML::Node& node, const std::string& path,
                                config::IssueSink& sink) {
  std::vector<PlanStep> plan;
  if (!node.IsDefined()) {
    return plan;
  }
  if (!node.IsSequence()) {
    sink.add(path, "expected a list of steps (goto / dwell), got " + config::describe_node(node),
             config::MapReader::line_of(node));
    return plan;
  }
  for (std::size_t i = 0; i < node.size(); ++i) {
    config::MapReader step(node[i], path + "[" + std::to_string(i) + "]", sink);
    PlanStep s;
    if (step.has("goto")) {
      std::array<double, 3> goal{};
      step.field("goto", goal);
      s.kind = PlanStep::Kind::go_to;
      s.goal = {goal[0], goal[1], goal[2]};
    } else if (step.has("dwell")) {
      step.field("dwell", s.dwell_s, config::at_least(0.0));
      s.kind = PlanStep::Kind::dwell;
    } else {
      sink.add(step.key_path(), "expected a step with 'goto: [x, y, yaw]' or 'dwell: seconds'",
               config::MapReader::line_of(node[i]));
    }
    step.finish();
    plan.push_back(s);
  }
  return plan;
}

}  // namespace

Scenario load_scenario(const std::filesystem::path& file) {
  const YAML::Node root = config::load_yaml_file(file);
  config::IssueSink sink(file.string());
  config::MapReader r(root, "", sink);
  const auto base = file.parent_path();
  Scenario s;
  s.file = file;
  std::string world;
  std::string map;
  std::string prohibition;
  std::string lane;
  r.required("name", s.name).required("world", world).field("map", map);
  r.field("prohibition_mask", prohibition).field("lane_mask", lane);
  r.field("layers", s.layers, config::one_of(known_layers()));
  r.field("time_limit_s", s.time_limit_s, config::greater_than(0.0));
  if (!r.has("layers")) {
    s.layers = known_layers();
  }
  if (!world.empty()) {
    s.world = base / world;
    check_exists(r, "world", s.world);
  }
  s.map = map.empty() ? s.world : base / map;
  if (!map.empty()) {
    check_exists(r, "map", s.map);
  }
  if (!prohibition.empty()) {
    s.prohibition_mask = base / prohibition;
    check_exists(r, "prohibition_mask", *s.prohibition_mask);
  }
  if (!lane.empty()) {
    s.lane_mask = base / lane;
    check_exists(r, "lane_mask", *s.lane_mask);
  }

  double default_radius = 0.3;
  std::string default_config;
  auto defaults = r.section("robot_defaults");
  defaults.field("radius", default_radius, config::greater_than(0.0))
      .field("config", default_config);
  defaults.finish();

  // Regions: a file name or an inline list.
  const YAML::Node regions = r.raw("regions");
  const double margin = core::default_region_margin_m(default_radius);
  if (regions.IsDefined() && regions.IsScalar()) {
    const auto region_file = base / regions.Scalar();
    if (!std::filesystem::exists(region_file)) {
      sink.add("regions", "expected an existing region file, got " + region_file.string(),
               config::MapReader::line_of(regions));
    } else {
      try {
        s.regions = config::load_regions_file(region_file, margin);
      } catch (const config::ConfigError& e) {
        for (const auto& issue : e.issues()) {
          sink.add(issue.key_path, issue.message + " (in " + issue.file + ")", issue.line);
        }
      }
    }
  } else {
    s.regions = config::read_regions(regions, margin, sink, "regions");
  }

  const YAML::Node robots = r.raw("robots");
  if (!robots.IsDefined() || !robots.IsSequence() || robots.size() == 0) {
    sink.add("robots", "expected a list of at least one robot", config::MapReader::line_of(root));
  } else {
    std::set<std::string> ids;
    for (std::size_t i = 0; i < robots.size(); ++i) {
      const std::string path = "robots[" + std::to_string(i) + "]";
      config::MapReader rr(robots[i], path, sink);
      ScenarioRobot robot;
      robot.radius_m = default_radius;
      std::array<double, 3> start{};
      std::string robot_config = default_config;
      rr.required("id", robot.id).required("start", start);
      rr.field("priority", robot.priority)
          .field("radius", robot.radius_m, config::greater_than(0.0));
      rr.field("config", robot_config);
      robot.start = {start[0], start[1], start[2]};
      robot.plan = read_plan(rr.raw("plan"), path + ".plan", sink);
      if (!robot.id.empty() && !ids.insert(robot.id).second) {
        rr.report("id", "expected a unique robot id, got '" + robot.id + "' again");
      }
      if (!robot_config.empty()) {
        robot.config = base / robot_config;
        if (!std::filesystem::exists(robot.config)) {
          rr.report("config", "expected an existing robot file, got " + robot.config.string());
        }
      }
      rr.finish();
      s.robots.push_back(std::move(robot));
    }
  }
  r.finish();
  sink.throw_if_any();
  return s;
}

}  // namespace amr::sim
