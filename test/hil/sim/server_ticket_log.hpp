#pragma once
// Reading `amr-traffic-server --log-tickets` output (tools/amr-traffic-server/ticket_log.hpp):
// when each robot's request for a region reached the arbiter, and in which order the region
// was granted. The HIL and fault tests state their preconditions with these.
#include <cstdlib>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace amr::hil {

/// [s since the server started] of the first `reserve REGION by ROBOT` in the log.
inline std::optional<double> first_request_s(const std::string& log, const std::string& region,
                                             const std::string& robot) {
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);) {
    const auto t = line.find("ticket t=");
    if (t == std::string::npos) {
      continue;
    }
    const auto what = line.find(" reserve ", t);
    if (what == std::string::npos) {
      continue;
    }
    std::istringstream words(line.substr(what + 9));
    std::string regions, by, id;
    words >> regions >> by >> id;
    if (by != "by" || id != robot) {
      continue;
    }
    std::istringstream list(regions);
    for (std::string r; std::getline(list, r, ',');) {
      if (r == region) {
        return std::strtod(line.c_str() + t + 9, nullptr);
      }
    }
  }
  return std::nullopt;
}

/// Robots in the order the log shows `granted REGION to ROBOT` (a robot's re-grants, e.g.
/// a re-asserted hold, count once per change of holder).
inline std::vector<std::string> grant_order(const std::string& log, const std::string& region) {
  std::vector<std::string> out;
  const std::string needle = "granted " + region + " to ";
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);) {
    if (line.find("ticket t=") == std::string::npos) {
      continue;
    }
    for (auto p = line.find(needle); p != std::string::npos; p = line.find(needle, p + 1)) {
      std::istringstream words(line.substr(p + needle.size()));
      std::string robot;
      words >> robot;
      while (!robot.empty() && (robot.back() == ';' || robot.back() == ',')) {
        robot.pop_back();
      }
      if (out.empty() || out.back() != robot) {
        out.push_back(robot);
      }
    }
  }
  return out;
}

/// [s since the server started] of the first line saying `granted REGION to ROBOT`.
inline std::optional<double> grant_time_s(const std::string& log, const std::string& region,
                                          const std::string& robot) {
  const std::string needle = "granted " + region + " to " + robot;
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);) {
    const auto t = line.find("ticket t=");
    const auto p = line.find(needle);
    if (t == std::string::npos || p == std::string::npos) {
      continue;
    }
    const char end = p + needle.size() < line.size() ? line[p + needle.size()] : ';';
    if (end == ';' || end == ' ') {
      return std::strtod(line.c_str() + t + 9, nullptr);
    }
  }
  return std::nullopt;
}

}  // namespace amr::hil
