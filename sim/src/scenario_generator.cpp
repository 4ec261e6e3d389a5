#include "amr/sim/scenario_generator.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <limits>
#include <set>
#include <sstream>

#include "amr/config/config_error.hpp"
#include "amr/config/regions_config.hpp"
#include "amr/config/robot_config.hpp"
#include "amr/core/angles.hpp"
#include "amr/core/cost_values.hpp"
#include "amr/costmap/costmap_builder.hpp"
#include "amr/costmap/map_io.hpp"
#include "amr/planning/global_planner.hpp"
#include "amr/sim/metrics.hpp"
#include "amr/sim/scenario_check.hpp"
#include "amr/traffic/traffic_config.hpp"

namespace amr::sim {

namespace {

namespace fs = std::filesystem;

/// SplitMix64: the same numbers on every platform and standard library (std:: distributions
/// are not specified bit for bit), so a seed gives the same scenario everywhere.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() noexcept {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }
  std::size_t below(std::size_t n) noexcept { return n == 0 ? 0 : next() % n; }
  template <class T>
  void shuffle(std::vector<T>& v) noexcept {
    for (std::size_t i = v.size(); i > 1; --i) {
      std::swap(v[i - 1], v[below(i)]);
    }
  }

 private:
  std::uint64_t state_;
};

core::Error bad(std::string message) {
  return core::make_error(core::ErrorCode::invalid_argument, std::move(message));
}

/// Numbers as the scenario file shows them: fixed, at most 4 decimals, no trailing zeros.
std::string num(double v, int decimals = 4) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(decimals);
  o << (std::abs(v) < 0.5 * std::pow(10.0, -decimals) ? 0.0 : v);
  std::string s = o.str();
  if (s.find('.') != std::string::npos) {
    s.erase(s.find_last_not_of('0') + 1);
    if (s.back() == '.') {
      s.pop_back();
    }
  }
  return s;
}

std::string point(core::Vec2 p) {
  return "[" + num(p.x) + ", " + num(p.y) + "]";
}

std::string pose(const core::Pose2& p) {
  return "[" + num(p.x) + ", " + num(p.y) + ", " + num(p.yaw, 5) + "]";
}

// ---------------------------------------------------------------------------------------------
// The site's files

struct SiteFiles {
  std::string map;          ///< relative to the scenario file
  std::string prohibition;  ///< empty: none
  std::string lanes;        ///< empty: none
  std::string regions;      ///< empty: none
};

costmap::MapMetadata metadata_of(const core::GridGeometry& g, const std::string& image) {
  costmap::MapMetadata m;
  m.image = image;
  m.resolution_m = g.resolution_m;
  m.origin = g.origin;
  return m;
}

std::string regions_yaml(const std::vector<core::Region>& regions) {
  std::string out =
      "# Exclusive regions (DESIGN.md): the same file feeds amr-traffic-server.\nregions:\n";
  for (const auto& r : regions) {
    out += "  - {id: " + r.id + ", polygon: [";
    const auto& v = r.hull.vertices();
    for (std::size_t i = 0; i < v.size(); ++i) {
      out += (i > 0 ? ", " : "") + point(v[i]);
    }
    out += "], margin: " + num(r.margin_m);
    if (!r.wait_points.empty()) {
      out += ", wait_points: [";
      for (std::size_t i = 0; i < r.wait_points.size(); ++i) {
        out += (i > 0 ? ", " : "") + point(r.wait_points[i]);
      }
      out += "]";
    }
    out += "}\n";
  }
  return out;
}

core::Status write_text(const fs::path& file, const std::string& text) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) {
    return core::make_error(core::ErrorCode::io_error, file.string() + ": cannot write");
  }
  return {};
}

core::Result<SiteFiles> write_site(const Site& site, const fs::path& dir) {
  SiteFiles files;
  const auto& g = site.occupancy.geometry();
  core::Grid<std::uint8_t> pixels(g);
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    pixels[i] = costmap::cost_to_pixel(site.occupancy[i]);
  }
  if (auto s = costmap::write_map(dir / "map.yaml", metadata_of(g, "map.pgm"), pixels); !s) {
    return s.error();
  }
  files.map = "map.yaml";
  if (site.keep_out) {
    core::Grid<std::uint8_t> mask(g);
    for (std::size_t i = 0; i < mask.size(); ++i) {
      mask[i] = (*site.keep_out)[i] >= core::kLethalCost ? 0 : 254;  // black = prohibited
    }
    if (auto s = costmap::write_map(dir / "keepout.yaml", metadata_of(g, "keepout.pgm"), mask);
        !s) {
      return s.error();
    }
    files.prohibition = "keepout.yaml";
  }
  if (site.lanes) {
    if (auto s =
            costmap::write_lane_mask(dir / "lanes.yaml", metadata_of(g, "lanes.png"), *site.lanes);
        !s) {
      return s.error();
    }
    files.lanes = "lanes.yaml";
  }
  if (!site.regions.empty()) {
    if (auto s = write_text(dir / "regions.yaml", regions_yaml(site.regions)); !s) {
      return s.error();
    }
    files.regions = "regions.yaml";
  }
  return files;
}

// ---------------------------------------------------------------------------------------------
// A user's site (--site traffic.yaml)

/// Places for homes and stations on a user's map: a 1 m lattice of free points with room
/// round them, outside every region's margin and off keep-out cells, all reachable from and
/// returning to one reference place under the lane rules (so every pair is).
core::Status place_on_user_site(Site& site, const config::RobotConfig& cfg, double radius_m) {
  const auto& g = site.occupancy.geometry();
  const double clearance = 0.4;  // [m] beyond the radius: room to pass a parked robot
  std::vector<core::Pose2> candidates;
  const double x_min = g.origin.x;
  const double y_min = g.origin.y;
  const double x_max = x_min + g.width * g.resolution_m;
  const double y_max = y_min + g.height * g.resolution_m;
  for (double y = std::floor(y_min) + 0.5; y < y_max; y += 1.0) {
    for (double x = std::floor(x_min) + 0.5; x < x_max; x += 1.0) {
      const core::Vec2 p{x, y};
      if (site.occupancy.value_at(p).value_or(core::kUnknownCost) != core::kFreeCost ||
          MetricsRecorder::world_gap_m(site.occupancy, p, radius_m, clearance) < clearance) {
        continue;
      }
      if (site.keep_out &&
          MetricsRecorder::world_gap_m(*site.keep_out, p, radius_m, clearance) < clearance) {
        continue;
      }
      bool in_region = false;
      for (const auto& r : site.regions) {
        in_region = in_region || r.hull.within_margin(p, r.margin_m + radius_m + 0.3);
      }
      if (in_region) {
        continue;
      }
      double yaw = 0.0;
      if (site.lanes) {
        const auto lane = site.lanes->value_at(p);
        if (lane && *lane <= core::kMaxLanePixel) {
          yaw = core::normalize_angle(core::lane_pixel_to_rad(*lane));
        }
      }
      candidates.push_back({x, y, yaw});
    }
  }
  if (candidates.size() < 2) {
    return bad("the site has fewer than 2 free places 1 m apart with " +
               num(radius_m + clearance, 2) + " m clearance outside its regions");
  }
  // Reference: the candidate nearest the candidates' centroid.
  core::Vec2 c{};
  for (const auto& p : candidates) {
    c = c + p.position();
  }
  c = (1.0 / static_cast<double>(candidates.size())) * c;
  const auto ref = *std::min_element(candidates.begin(), candidates.end(), [&](auto& a, auto& b) {
    return core::distance(a.position(), c) < core::distance(b.position(), c);
  });
  const auto blocked = footprint_blocked(site.occupancy, site.keep_out ? &*site.keep_out : nullptr,
                                         radius_m + cfg.costmap.footprint_padding_m);
  auto params =
      planning::GlobalPlannerParams::from_config(cfg.planning, costmap::lane_rule_of(cfg.costmap));
  params.allow_unknown = false;
  params.goal_tolerance_m = 0.0;
  params.lethal_cost = core::kLethalCost;
  planning::GlobalPlanner planner(params);
  planning::GlobalPlan plan;
  const auto reach = [&](const core::Pose2& a, const core::Pose2& b) {
    const planning::PlanRequest req{a, b, &blocked, site.lanes ? &*site.lanes : nullptr, {}};
    return planner.plan(req, plan) == planning::PlanStatus::ok;
  };
  std::vector<core::Pose2> kept;
  for (const auto& p : candidates) {
    if (reach(ref, p) && reach(p, ref)) {
      kept.push_back(p);
    }
  }
  // Alternate homes and stations along the lattice, so both spread over the whole site.
  for (std::size_t i = 0; i < kept.size(); ++i) {
    (i % 2 == 0 ? site.homes : site.stations).push_back(kept[i]);
  }
  return {};
}

core::Result<std::pair<Site, SiteFiles>> load_user_site(const fs::path& traffic_yaml,
                                                        const config::RobotConfig& cfg,
                                                        double radius_m, const fs::path& out_dir) {
  traffic::TrafficConfig tc;
  try {
    tc = traffic::load_traffic_config(traffic_yaml);
  } catch (const config::ConfigError& e) {
    return bad(e.what());
  }
  if (tc.map.empty()) {
    return bad(traffic_yaml.string() + ": map: expected the site's map_server YAML, got nothing");
  }
  Site site;
  auto map = costmap::load_map(tc.map);
  if (!map) {
    return map.error();
  }
  site.occupancy = std::move(map->costs);
  const auto rel = [&](const fs::path& p) {
    return fs::relative(fs::absolute(p), fs::absolute(out_dir)).generic_string();
  };
  SiteFiles files;
  files.map = rel(tc.map);
  if (!tc.prohibition_mask.empty()) {
    auto k = costmap::load_map(tc.prohibition_mask);
    if (!k) {
      return k.error();
    }
    site.keep_out = std::move(k->costs);
    files.prohibition = rel(tc.prohibition_mask);
  }
  if (!tc.lane_mask.empty()) {
    auto l = costmap::load_lane_mask(tc.lane_mask);
    if (!l) {
      return l.error();
    }
    site.lanes = std::move(*l);
    files.lanes = rel(tc.lane_mask);
  }
  if (!tc.regions.empty()) {
    try {
      site.regions =
          config::load_regions_file(tc.regions, core::default_region_margin_m(tc.robot_radius_m));
    } catch (const config::ConfigError& e) {
      return bad(e.what());
    }
    files.regions = rel(tc.regions);
  }
  if (auto s = place_on_user_site(site, cfg, radius_m); !s) {
    return core::make_error(s.error().code, traffic_yaml.string() + ": " + s.error().message);
  }
  return std::make_pair(std::move(site), std::move(files));
}

// ---------------------------------------------------------------------------------------------
// Robots and missions

struct RobotPlan {
  std::string id;
  core::Pose2 start;
  int priority = 1;
  std::vector<PlanStep> steps;
};

std::vector<RobotPlan> plan_robots(const Site& site, int n, Rng& rng) {
  std::vector<RobotPlan> robots;
  std::vector<std::size_t> homes(site.homes.size());
  for (std::size_t i = 0; i < homes.size(); ++i) {
    homes[i] = i;
  }
  if (site.symmetric) {
    const double dwell = rng.below(2) == 0 ? 0.0 : 3.0;  // the same for all: symmetry holds
    for (int i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      RobotPlan r{"amr_" + std::to_string(i + 1), site.homes[k], 1, {}};
      r.steps.push_back({PlanStep::Kind::go_to, site.stations[k], 0.0});
      if (dwell > 0.0) {
        r.steps.push_back({PlanStep::Kind::dwell, {}, dwell});
      }
      r.steps.push_back({PlanStep::Kind::go_to, site.homes[k], 0.0});
      robots.push_back(std::move(r));
    }
    return robots;
  }
  rng.shuffle(homes);
  // used[j]: stations some robot visits as its j-th station (no two at once).
  std::vector<std::multiset<std::size_t>> used(2);
  for (int i = 0; i < n; ++i) {
    RobotPlan r{"amr_" + std::to_string(i + 1),
                site.homes[homes[static_cast<std::size_t>(i)]],
                1 + static_cast<int>(rng.below(3)),
                {}};
    const std::size_t visits = site.stations.empty() ? 0 : 1 + rng.below(2);
    std::optional<std::size_t> previous;
    for (std::size_t j = 0; j < visits; ++j) {
      // Stations nobody else visits as its j-th; when more robots than stations, the least
      // used ones: the later robot waits there for the earlier one to move on.
      std::vector<std::size_t> free;
      std::size_t least = std::numeric_limits<std::size_t>::max();
      for (std::size_t s = 0; s < site.stations.size(); ++s) {
        if (s != previous) {
          least = std::min(least, used[j].count(s));
        }
      }
      for (std::size_t s = 0; s < site.stations.size(); ++s) {
        if (s != previous && used[j].count(s) == least) {
          free.push_back(s);
        }
      }
      if (free.empty()) {
        break;
      }
      const std::size_t s = free[rng.below(free.size())];
      used[j].insert(s);
      previous = s;
      r.steps.push_back({PlanStep::Kind::go_to, site.stations[s], 0.0});
      if (rng.below(2) == 0) {
        r.steps.push_back({PlanStep::Kind::dwell, {}, 2.0 + static_cast<double>(rng.below(4))});
      }
    }
    r.steps.push_back({PlanStep::Kind::go_to, r.start, 0.0});
    robots.push_back(std::move(r));
  }
  return robots;
}

std::string scenario_yaml(const GeneratorOptions& o, const std::string& name,
                          const SiteFiles& files, const std::vector<RobotPlan>& robots,
                          double time_limit_s) {
  std::ostringstream y;
  y << "# Generated by `amr scenario generate`"
    << (o.site ? " --site " + o.site->filename().string()
               : " --layout " + std::string(to_string(o.layout)))
    << " --robots " << o.robots << " --seed " << o.seed << " (docs/fleet-suite.md).\n";
  y << "name: " << name << "\n";
  y << "world: " << files.map << "\n";
  if (!files.prohibition.empty()) {
    y << "prohibition_mask: " << files.prohibition << "\n";
  }
  if (!files.lanes.empty()) {
    y << "lane_mask: " << files.lanes << "\n";
  }
  if (!files.regions.empty()) {
    y << "regions: " << files.regions << "\n";
  }
  y << "robot_defaults: {radius: " << num(o.robot_radius_m) << ", config: robot.yaml}\n";
  y << "robots:\n";
  for (const auto& r : robots) {
    y << "  - id: " << r.id << "\n";
    y << "    start: " << pose(r.start) << "\n";
    y << "    priority: " << r.priority << "\n";
    y << "    plan:\n";
    for (const auto& s : r.steps) {
      if (s.kind == PlanStep::Kind::go_to) {
        y << "      - goto: " << pose(s.goal) << "\n";
      } else {
        y << "      - dwell: " << num(s.dwell_s) << "\n";
      }
    }
  }
  y << "time_limit_s: " << num(time_limit_s, 0) << "\n";
  return y.str();
}

/// Generous enough for waiting in turn: twice the longer of the slowest robot's route alone
/// (at 0.5 m/s, plus its dwells) and the busiest exclusive region's turn-by-turn time, plus
/// 10 s per robot and a minute to start up and settle. A region is passed one robot at a
/// time, so twelve passes of a corridor take twelve crossings end to end however short each
/// route is (a 6-robot corridor scenario needed 385 s against 250 s from the routes alone).
double time_limit_of(const std::vector<RobotPlan>& robots, const ScenarioCheck& check) {
  double slowest = 0.0;
  for (std::size_t i = 0; i < robots.size(); ++i) {
    double dwell = 0.0;
    for (const auto& s : robots[i].steps) {
      dwell += s.dwell_s;
    }
    slowest = std::max(slowest, check.route_length_m[i] / 0.5 + dwell);
  }
  for (const RegionLoad& r : check.region_load) {
    slowest = std::max(slowest, region_turns_s(r));
  }
  return std::ceil((60.0 + 2.0 * slowest + 10.0 * static_cast<double>(robots.size())) / 10.0) *
         10.0;
}

}  // namespace

std::string default_scenario_name(const GeneratorOptions& o) {
  const std::string base = o.site ? o.site->stem().string() : std::string(to_string(o.layout));
  return base + "_" + std::to_string(o.robots) + "r_s" + std::to_string(o.seed);
}

core::Result<GeneratedScenario> generate_scenario(const GeneratorOptions& o) {
  if (o.robots < 1) {
    return bad("--robots: expected at least 1, got " + std::to_string(o.robots));
  }
  if (o.out_dir.empty()) {
    return bad("--out: expected a folder");
  }
  if (o.robot_config.empty() || !fs::exists(o.robot_config)) {
    return bad("--robot-config: expected an existing robot.yaml, got '" + o.robot_config.string() +
               "'");
  }
  auto cfg = config::try_load_robot_config(o.robot_config);
  if (!cfg) {
    return cfg.error();
  }
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) {
    return core::make_error(core::ErrorCode::io_error,
                            o.out_dir.string() + ": cannot create: " + ec.message());
  }
  Site site;
  SiteFiles files;
  std::uint64_t salt = 0;
  if (o.site) {
    auto loaded = load_user_site(*o.site, *cfg, o.robot_radius_m, o.out_dir);
    if (!loaded) {
      return loaded.error();
    }
    site = std::move(loaded->first);
    files = std::move(loaded->second);
    salt = 0x5173;
  } else {
    auto built = build_layout(o.layout, o.features, o.seed);
    if (!built) {
      return built.error();
    }
    site = std::move(*built);
    auto written = write_site(site, o.out_dir);
    if (!written) {
      return written.error();
    }
    files = std::move(*written);
    salt = static_cast<std::uint64_t>(o.layout) + 1;
  }
  const auto capacity =
      std::min(site.homes.size(), site.symmetric ? site.stations.size() : site.homes.size());
  if (static_cast<std::size_t>(o.robots) > capacity) {
    return bad(
        "--robots: " + (o.site ? o.site->string() : "layout " + std::string(to_string(o.layout))) +
        " has homes for at most " + std::to_string(capacity) + " robots, asked for " +
        std::to_string(o.robots));
  }
  // Copy robot.yaml byte for byte: the scenario runs with exactly the user's defaults.
  {
    std::ifstream in(o.robot_config, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    if (auto s = write_text(o.out_dir / "robot.yaml", text.str()); !s) {
      return s.error();
    }
  }
  Rng rng(o.seed * 0x100000001B3ULL + salt);
  const auto robots = plan_robots(site, o.robots, rng);
  const std::string name = o.name.empty() ? default_scenario_name(o) : o.name;
  const fs::path file = o.out_dir / "scenario.yaml";

  // Write, read back and check what a user would run; then fix the time limit from the routes.
  double limit = 600.0;
  ScenarioCheck check;
  for (int pass = 0; pass < 2; ++pass) {
    if (auto s = write_text(file, scenario_yaml(o, name, files, robots, limit)); !s) {
      return s.error();
    }
    GeneratedScenario g;
    g.file = file;
    try {
      g.scenario = load_scenario(file);
    } catch (const config::ConfigError& e) {
      return bad(std::string("generated scenario does not load: ") + e.what());
    }
    if (pass == 1) {
      return g;
    }
    auto c = check_scenario(g.scenario);
    if (!c) {
      return c.error();
    }
    if (!c->problems.empty()) {
      std::string message = file.string() + ": the generated scenario does not hold up:";
      for (const auto& p : c->problems) {
        message += "\n  " + p;
      }
      return bad(message);
    }
    limit = time_limit_of(robots, *c);
  }
  return bad("unreachable");
}

core::Status write_single_robot_scenario(const fs::path& scenario_file, const std::string& robot_id,
                                         const fs::path& out_file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(scenario_file.string());
  } catch (const YAML::Exception& e) {
    return core::make_error(core::ErrorCode::parse_error, scenario_file.string() + ": " + e.what());
  }
  const fs::path base = fs::absolute(scenario_file).parent_path();
  const auto absolute = [&](YAML::Node node) {
    if (node && node.IsScalar()) {
      node = (base / node.Scalar()).lexically_normal().string();
    }
  };
  for (const char* key : {"world", "map", "prohibition_mask", "lane_mask", "regions"}) {
    absolute(root[key]);
  }
  if (root["robot_defaults"]) {
    absolute(root["robot_defaults"]["config"]);
  }
  YAML::Node kept(YAML::NodeType::Sequence);
  for (const auto& r : root["robots"]) {
    if (r["id"] && r["id"].as<std::string>() == robot_id) {
      YAML::Node copy = YAML::Clone(r);
      absolute(copy["config"]);
      kept.push_back(copy);
    }
  }
  if (kept.size() != 1) {
    return core::make_error(
        core::ErrorCode::not_found,
        scenario_file.string() + ": robots: no robot with id '" + robot_id + "'");
  }
  root["robots"] = kept;
  root["name"] = root["name"].as<std::string>("scenario") + "_alone_" + robot_id;
  YAML::Emitter out;
  out << root;
  return write_text(out_file, std::string(out.c_str()) + "\n");
}

}  // namespace amr::sim
