#include "amr/sim/fleet_suite.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>

#include "amr/config/yaml_reader.hpp"

namespace amr::sim {

namespace {

using nlohmann::ordered_json;

std::string layout_names() {
  return "aisles, loop, junction, corridor or mixed";
}

std::string feature_suffix(const LayoutFeatures& f) {
  std::string s;
  const auto add = [&](const std::optional<bool>& v, const char* on, const char* off) {
    if (v) {
      s += *v ? on : off;
    }
  };
  add(f.lanes, "_lanes", "_nolanes");
  add(f.keep_out, "_ko", "_noko");
  add(f.regions, "_reg", "_noreg");
  add(f.wait_points, "_wp", "_nowp");
  return s;
}

std::string fixed(double v, int digits) {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(digits);
  o << v;
  return o.str();
}

ordered_json number_or_null(const std::optional<double>& v) {
  return v ? ordered_json(*v) : ordered_json(nullptr);
}

}  // namespace

std::vector<SuiteEntry> load_suite_list(const std::filesystem::path& file) {
  const YAML::Node root = config::load_yaml_file(file);
  config::IssueSink sink(file.string());
  config::MapReader r(root, "", sink);
  const YAML::Node list = r.raw("scenarios");
  std::vector<SuiteEntry> entries;
  if (!list.IsDefined() || !list.IsSequence() || list.size() == 0) {
    sink.add("scenarios",
             "expected a list of at least one scenario, got " + config::describe_node(list),
             config::MapReader::line_of(root));
  } else {
    std::set<std::string> names;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string path = "scenarios[" + std::to_string(i) + "]";
      config::MapReader e(list[i], path, sink);
      SuiteEntry entry;
      std::string layout;
      int seed = 1;
      e.required("layout", layout,
                 config::one_of({"aisles", "loop", "junction", "corridor", "mixed"}));
      e.required("robots", entry.robots, config::in_range(1, 64));
      e.required("seed", seed, config::at_least(0));
      e.field("name", entry.name);
      const auto feature = [&](const char* key, std::optional<bool>& out) {
        if (e.has(key)) {
          bool v = false;
          e.field(key, v);
          out = v;
        }
      };
      feature("lanes", entry.features.lanes);
      feature("keep_out", entry.features.keep_out);
      feature("regions", entry.features.regions);
      feature("wait_points", entry.features.wait_points);
      e.finish();
      const auto kind = parse_layout(layout);
      if (!kind) {
        if (!layout.empty()) {
          sink.add(path + ".layout", "expected " + layout_names() + ", got " + layout,
                   config::MapReader::line_of(list[i]));
        }
        continue;
      }
      entry.layout = *kind;
      entry.seed = static_cast<std::uint64_t>(seed);
      if (entry.name.empty()) {
        entry.name = std::string(to_string(entry.layout)) + "_" + std::to_string(entry.robots) +
                     "r_s" + std::to_string(seed) + feature_suffix(entry.features);
      }
      if (!names.insert(entry.name).second) {
        sink.add(path + ".name", "expected a unique scenario name, got " + entry.name + " again",
                 config::MapReader::line_of(list[i]));
      }
      entries.push_back(std::move(entry));
    }
  }
  r.finish();
  sink.throw_if_any();
  return entries;
}

SuiteResult score_run(const SuiteEntry& entry, const Metrics& m,
                      const std::map<std::string, double>& alone_time_s) {
  SuiteResult r;
  r.entry = entry;
  r.ran = true;
  r.completed = m.completed;
  r.collisions = m.collisions;
  r.region_violations = m.region_violations;
  r.deadlock = m.deadlock;
  r.sim_time_s = m.sim_time_s;
  r.wall_time_s = m.wall_time_s;
  double rmse_sum = 0.0;
  double ratio_sum = 0.0;
  int ratios = 0;
  for (const auto& [id, rm] : m.robots) {
    r.abandoned += static_cast<int>(rm.abandoned);
    r.stuck_episodes += rm.stuck_episodes;
    r.lane_violation_s += rm.lane_violation_s;
    rmse_sum += rm.loc_rmse_m;
    r.loc_rmse_max_m = std::max(r.loc_rmse_max_m, rm.loc_rmse_m);
    const auto alone = alone_time_s.find(id);
    if (alone != alone_time_s.end() && alone->second > 0.0) {
      ratio_sum += (rm.reached ? rm.time_s : m.sim_time_s) / alone->second;
      ++ratios;
    }
  }
  if (!m.robots.empty()) {
    r.loc_rmse_mean_m = rmse_sum / static_cast<double>(m.robots.size());
  }
  if (ratios > 0) {
    r.time_ratio_mean = ratio_sum / ratios;
  }
  r.stuck = m.stuck;
  for (const auto& e : m.stuck) {
    r.stuck_unrecovered += e.recovered ? 0 : 1;
  }
  r.waits.assign(m.waits.begin(), m.waits.begin() + static_cast<std::ptrdiff_t>(
                                                        std::min<std::size_t>(m.waits.size(), 3)));
  return r;
}

std::string suite_json(const std::vector<SuiteResult>& results) {
  ordered_json j;
  j["scenarios"] = ordered_json::array();
  int completed = 0;
  int collisions = 0;
  int violations = 0;
  int deadlocks = 0;
  int abandoned = 0;
  int stuck = 0;
  int unrecovered = 0;
  int failed_to_run = 0;
  double wall = 0.0;
  for (const auto& r : results) {
    ordered_json s;
    s["name"] = r.entry.name;
    s["layout"] = std::string(to_string(r.entry.layout));
    s["robots"] = r.entry.robots;
    s["seed"] = r.entry.seed;
    s["completed"] = r.completed;
    s["collisions"] = r.collisions;
    s["region_violations"] = r.region_violations;
    s["deadlock"] = r.deadlock;
    s["abandoned"] = r.abandoned;
    s["stuck_episodes"] = r.stuck_episodes;
    s["loc_rmse_mean_m"] = r.loc_rmse_mean_m;
    s["loc_rmse_max_m"] = r.loc_rmse_max_m;
    s["lane_violation_s"] = r.lane_violation_s;
    s["time_ratio_mean"] = number_or_null(r.time_ratio_mean);
    s["wall_time_s"] = r.wall_time_s;
    // Beyond DESIGN.md's list.
    s["ran"] = r.ran;
    if (!r.error.empty()) {
      s["error"] = r.error;
    }
    s["sim_time_s"] = r.sim_time_s;
    s["stuck_unrecovered"] = r.stuck_unrecovered;
    s["waits"] = ordered_json::array();
    for (const auto& w : r.waits) {
      s["waits"].push_back({{"place", w.place}, {"wait_s", w.wait_s}, {"robots", w.robots}});
    }
    s["stuck"] = ordered_json::array();
    for (const auto& e : r.stuck) {
      s["stuck"].push_back({{"robot", e.robot},
                            {"start_s", e.start_s},
                            {"duration_s", e.duration_s},
                            {"x", e.where.x},
                            {"y", e.where.y},
                            {"activity", e.activity},
                            {"recovered", e.recovered}});
    }
    j["scenarios"].push_back(std::move(s));
    completed += r.completed ? 1 : 0;
    collisions += r.collisions;
    violations += r.region_violations;
    deadlocks += r.deadlock ? 1 : 0;
    abandoned += r.abandoned;
    stuck += r.stuck_episodes;
    unrecovered += r.stuck_unrecovered;
    failed_to_run += r.ran ? 0 : 1;
    wall += r.wall_time_s;
  }
  j["summary"] = {{"scenarios", results.size()},
                  {"completed", completed},
                  {"collisions", collisions},
                  {"region_violations", violations},
                  {"deadlocks", deadlocks},
                  {"abandoned", abandoned},
                  {"stuck_episodes", stuck},
                  {"stuck_unrecovered", unrecovered},
                  {"not_run", failed_to_run},
                  {"completed_percent",
                   results.empty() ? 0.0 : 100.0 * completed / static_cast<double>(results.size())},
                  {"wall_time_s", wall}};
  return j.dump(2) + "\n";
}

std::string suite_table(const std::vector<SuiteResult>& results) {
  std::ostringstream o;
  std::size_t w = 8;
  for (const auto& r : results) {
    w = std::max(w, r.entry.name.size());
  }
  const auto col = [&](const std::string& s, std::size_t width) {
    std::string c = s;
    if (c.size() < width) {
      c.insert(0, width - c.size(), ' ');
    }
    return " " + c;
  };
  o << std::left << std::setw(static_cast<int>(w)) << "scenario" << col("done", 5) << col("coll", 4)
    << col("regv", 5) << col("dead", 4) << col("aband", 5) << col("stuck", 5) << col("rmse", 5)
    << col("max", 5) << col("lane_s", 6) << col("t/alone", 7) << col("wall_s", 6)
    << "  longest wait / stuck\n";
  int completed = 0;
  int collisions = 0;
  int violations = 0;
  int deadlocks = 0;
  int abandoned = 0;
  int stuck = 0;
  int unrecovered = 0;
  double wall = 0.0;
  for (const auto& r : results) {
    o << std::left << std::setw(static_cast<int>(w)) << r.entry.name;
    if (!r.ran) {
      o << "  not run: " << r.error << "\n";
      continue;
    }
    std::string where;
    if (!r.waits.empty()) {
      where = "wait " + r.waits.front().place + " " + fixed(r.waits.front().wait_s, 0) + " s";
    }
    if (!r.stuck.empty()) {
      const auto worst = std::max_element(
          r.stuck.begin(), r.stuck.end(),
          [](const StuckEpisode& a, const StuckEpisode& b) { return a.duration_s < b.duration_s; });
      where += (where.empty() ? "" : "; ") + std::string("stuck ") + worst->robot + " (" +
               fixed(worst->where.x, 1) + "," + fixed(worst->where.y, 1) + ") " +
               fixed(worst->duration_s, 0) + " s " + worst->activity.substr(0, 60);
    }
    o << col(r.completed ? "yes" : "NO", 5) << col(std::to_string(r.collisions), 4)
      << col(std::to_string(r.region_violations), 5) << col(r.deadlock ? "yes" : "-", 4)
      << col(std::to_string(r.abandoned), 5) << col(std::to_string(r.stuck_episodes), 5)
      << col(fixed(r.loc_rmse_mean_m, 2), 5) << col(fixed(r.loc_rmse_max_m, 2), 5)
      << col(fixed(r.lane_violation_s, 1), 6)
      << col(r.time_ratio_mean ? fixed(*r.time_ratio_mean, 2) : "-", 7)
      << col(fixed(r.wall_time_s, 1), 6) << "  " << where << "\n";
    completed += r.completed ? 1 : 0;
    collisions += r.collisions;
    violations += r.region_violations;
    deadlocks += r.deadlock ? 1 : 0;
    abandoned += r.abandoned;
    stuck += r.stuck_episodes;
    unrecovered += r.stuck_unrecovered;
    wall += r.wall_time_s;
  }
  o << "summary: " << completed << "/" << results.size() << " completed ("
    << fixed(results.empty() ? 0.0 : 100.0 * completed / static_cast<double>(results.size()), 1)
    << " %), collisions " << collisions << ", region violations " << violations << ", deadlocks "
    << deadlocks << ", goals abandoned " << abandoned << ", stuck episodes " << stuck << " ("
    << unrecovered << " unrecovered), sim wall time " << fixed(wall, 0) << " s\n";
  return o.str();
}

core::Result<Metrics> metrics_from_json(const std::string& text) {
  Metrics m;
  try {
    const auto j = nlohmann::json::parse(text);
    m.scenario = j.at("scenario").get<std::string>();
    m.completed = j.at("completed").get<bool>();
    m.deadlock = j.at("deadlock").get<bool>();
    m.sim_time_s = j.at("sim_time_s").get<double>();
    m.wall_time_s = j.at("wall_time_s").get<double>();
    m.collisions = j.at("collisions").get<int>();
    m.min_separation_m = j.at("min_separation_m").get<double>();
    m.region_violations = j.at("region_violations").get<int>();
    for (const auto& [id, r] : j.at("robots").items()) {
      RobotMetrics rm;
      rm.reached = r.at("reached").get<bool>();
      rm.time_s = r.at("time_s").get<double>();
      rm.path_length_m = r.at("path_length_m").get<double>();
      rm.prohibited_s = r.at("prohibited_s").get<double>();
      rm.lane_violation_s = r.at("lane_violation_s").get<double>();
      rm.wait_s = r.at("wait_s").get<double>();
      rm.loc_rmse_m = r.at("loc_rmse_m").get<double>();
      rm.min_clearance_m = r.at("min_clearance_m").get<double>();
      rm.abandoned = r.at("abandoned").get<std::size_t>();
      rm.stuck_episodes = r.at("stuck_episodes").get<int>();
      m.robots[id] = rm;
    }
    for (const auto& [id, r] : j.at("regions").items()) {
      m.regions[id] = {r.at("max_occupancy").get<int>(),
                       r.at("entries").get<std::vector<std::string>>()};
    }
    for (const auto& e : j.at("stuck")) {
      m.stuck.push_back({e.at("robot").get<std::string>(),
                         e.at("start_s").get<double>(),
                         e.at("duration_s").get<double>(),
                         {e.at("x").get<double>(), e.at("y").get<double>()},
                         e.at("activity").get<std::string>(),
                         e.at("recovered").get<bool>()});
    }
    for (const auto& w : j.at("waits")) {
      m.waits.push_back({w.at("place").get<std::string>(), w.at("wait_s").get<double>(),
                         w.at("robots").get<std::vector<std::string>>()});
    }
  } catch (const nlohmann::json::exception& e) {
    return core::make_error(core::ErrorCode::parse_error, std::string("metrics.json: ") + e.what());
  }
  return m;
}

}  // namespace amr::sim
