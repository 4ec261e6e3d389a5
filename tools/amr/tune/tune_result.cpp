#include "tune_result.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace amr::tools::tune {

bool read_metrics(const std::filesystem::path& file, SetResult& r) {
  std::ifstream in(file);
  if (!in) {
    r.error = file.string() + ": missing (the simulator did not finish)";
    return false;
  }
  try {
    const auto j = nlohmann::json::parse(in);
    const auto& robots = j.at("robots");
    r.failures = j.at("collisions").get<int>();
    r.time_to_goal_s = 0.0;
    r.path_length_m = 0.0;
    r.min_clearance_m = 0.0;
    bool first = true;
    for (const auto& [id, m] : robots.items()) {
      const bool reached = m.at("reached").get<bool>();
      r.failures += reached ? 0 : 1;
      r.failures += m.at("prohibited_s").get<double>() > 0.0 ? 1 : 0;
      r.failures += m.at("lane_violation_s").get<double>() > 0.0 ? 1 : 0;
      const double t = reached ? m.at("time_s").get<double>() : j.at("sim_time_s").get<double>();
      r.time_to_goal_s = std::max(r.time_to_goal_s, t);
      r.path_length_m += m.at("path_length_m").get<double>();
      const double c = m.at("min_clearance_m").get<double>();
      r.min_clearance_m = first ? c : std::min(r.min_clearance_m, c);
      first = false;
    }
    r.multi_robot = robots.size() > 1;
    r.min_separation_m = j.at("min_separation_m").get<double>();
    r.wall_s = j.at("wall_time_s").get<double>();
  } catch (const nlohmann::json::exception& e) {
    r.error = file.string() + ": " + e.what();
    return false;
  }
  r.ran = true;
  return true;
}

void rank(std::vector<SetResult>& results) {
  std::stable_sort(results.begin(), results.end(), [](const SetResult& a, const SetResult& b) {
    if (a.ran != b.ran) {
      return a.ran;
    }
    if (a.failures != b.failures) {
      return a.failures < b.failures;
    }
    if (a.time_to_goal_s != b.time_to_goal_s) {
      return a.time_to_goal_s < b.time_to_goal_s;
    }
    if (a.path_length_m != b.path_length_m) {
      return a.path_length_m < b.path_length_m;
    }
    if (a.min_clearance_m != b.min_clearance_m) {
      return a.min_clearance_m > b.min_clearance_m;
    }
    return a.index < b.index;
  });
}

std::string table(const std::vector<SetResult>& ranked) {
  std::size_t label_width = 10;
  for (const auto& r : ranked) {
    label_width = std::max(label_width, r.label.size());
  }
  std::ostringstream o;
  o << std::fixed << std::setprecision(2);
  o << std::left << std::setw(5) << "rank" << std::setw(static_cast<int>(label_width) + 2)
    << "parameters" << std::right << std::setw(9) << "failures" << std::setw(12) << "to goal s"
    << std::setw(11) << "path m" << std::setw(14) << "clearance m" << std::setw(15)
    << "separation m"
    << "  run\n";
  int place = 1;
  for (const auto& r : ranked) {
    o << std::left << std::setw(5) << place++ << std::setw(static_cast<int>(label_width) + 2)
      << r.label << std::right;
    if (!r.ran) {
      o << std::setw(9) << r.failures << "  error: " << r.error << "\n";
      continue;
    }
    o << std::setw(9) << r.failures << std::setw(12) << r.time_to_goal_s << std::setw(11)
      << r.path_length_m << std::setw(14) << r.min_clearance_m;
    if (r.multi_robot) {
      o << std::setw(15) << r.min_separation_m;
    } else {
      o << std::setw(15) << "-";
    }
    o << "  " << r.dir.string() << "\n";
  }
  return o.str();
}

std::string to_json(const std::vector<SetResult>& ranked) {
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  for (const auto& r : ranked) {
    nlohmann::ordered_json row;
    row["parameters"] = r.label;
    row["ran"] = r.ran;
    row["failures"] = r.failures;
    row["time_to_goal_s"] = r.time_to_goal_s;
    row["path_length_m"] = r.path_length_m;
    row["min_clearance_m"] = r.min_clearance_m;
    if (r.multi_robot) {
      row["min_separation_m"] = r.min_separation_m;
    }
    row["wall_time_s"] = r.wall_s;
    row["dir"] = r.dir.string();
    if (!r.ran) {
      row["error"] = r.error;
    }
    j.push_back(std::move(row));
  }
  return j.dump(2) + "\n";
}

}  // namespace amr::tools::tune
