#include "daemon_options.hpp"
#include "amr/config/comm_config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "amr/comm/topics.hpp"
#include "args.hpp"

namespace amr::tools {
namespace {

core::Pose2 parse_pose(const std::string& text) {
  std::vector<double> v;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = text.find(',', start);
    const std::string word =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    char* end = nullptr;
    const double x = std::strtod(word.c_str(), &end);
    if (word.empty() || end != word.c_str() + word.size() || !std::isfinite(x)) {
      throw UsageError("--pose: expected X,Y,YAW (finite numbers), got \"" + text + "\"");
    }
    v.push_back(x);
    if (comma == std::string::npos) {
      break;
    }
    start = comma + 1;
  }
  if (v.size() != 3) {
    throw UsageError("--pose: expected X,Y,YAW (three numbers), got \"" + text + "\"");
  }
  return {v[0], v[1], v[2]};
}

std::vector<core::Vec2> parse_probe_points(const std::string& text) {
  std::vector<core::Vec2> points;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t end = std::min(text.find(';', begin), text.size());
    const std::string item = text.substr(begin, end - begin);
    const auto comma = item.find(',');
    char* x_end = nullptr;
    char* y_end = nullptr;
    const double x = comma == std::string::npos ? NAN : std::strtod(item.c_str(), &x_end);
    const double y =
        comma == std::string::npos ? NAN : std::strtod(item.c_str() + comma + 1, &y_end);
    if (!std::isfinite(x) || !std::isfinite(y) || x_end != item.c_str() + comma ||
        y_end != item.c_str() + item.size()) {
      throw UsageError("--costmap-probe: expected X,Y points separated by ';', got \"" + item +
                       "\"");
    }
    points.push_back({x, y});
    begin = end + 1;
  }
  if (points.size() > 16) {
    throw UsageError("--costmap-probe: at most 16 points");
  }
  return points;
}

}  // namespace

DaemonOptions parse_daemon_options(std::span<const std::string> argv) {
  const Args args(argv,
                  {"config", "robot", "can", "lidar", "domain", "profile", "pose", "priority",
                   "rt-priority", "map-timeout-s", "dwa", "costmap-probe"},
                  {"no-mlock"});
  if (!args.positional().empty()) {
    throw UsageError("unexpected argument \"" + args.positional()[0] + "\"");
  }
  DaemonOptions o;
  o.config_file = args.required("config");
  o.robot_id = args.required("robot");
  if (!comm::valid_robot_id(o.robot_id)) {
    throw UsageError("--robot: \"" + o.robot_id +
                     "\" is not a valid robot id (letters, digits, _; not starting with a digit)");
  }
  o.config = config::load_robot_config(o.config_file);  // ConfigError names file and key
  o.can = args.get_or("can", o.config.can.interface);
  const std::string lidar = args.get_or("lidar", "topic");
  if (lidar == "topic") {
    o.lidar = LidarSource::topic;
  } else if (lidar == "none") {
    o.lidar = LidarSource::none;
  } else {
    throw UsageError("--lidar: expected topic or none, got \"" + lidar + "\"");
  }
  const long long domain = args.integer_or("domain", o.config.comm.domain_id);
  if (!amr::config::valid_domain_id(domain)) {
    throw UsageError(std::string("--domain: expected ") + amr::config::kDomainIdRange);
  }
  o.config.comm.domain_id = static_cast<int>(domain);
  o.config.comm.transport = args.get_or("profile", o.config.comm.transport);
  if (o.config.comm.transport != "local" && o.config.comm.transport != "network") {
    throw UsageError("--profile: expected local or network, got \"" + o.config.comm.transport +
                     "\"");
  }
  if (const auto pose = args.get("pose")) {
    o.initial_pose = parse_pose(*pose);
  }
  o.priority = static_cast<int>(args.integer_or("priority", 0));
  const long long rt = args.integer_or("rt-priority", o.config.control.rt_priority);
  if (rt < 0 || rt > 99) {
    throw UsageError("--rt-priority: expected 0..99 (0 = SCHED_OTHER)");
  }
  o.config.control.rt_priority = static_cast<int>(rt);
  // robot.yaml keeps costmap.rt_priority below control's; the override must too.
  if (o.config.costmap.rt_priority > 0 && rt <= o.config.costmap.rt_priority) {
    throw UsageError("--rt-priority: expected a priority above costmap.rt_priority (" +
                     std::to_string(o.config.costmap.rt_priority) + ") of " +
                     o.config_file.string() + ", got " + std::to_string(rt));
  }
  if (args.flag("no-mlock")) {
    o.config.control.lock_memory = false;
  }
  o.map_timeout_s = args.number_or("map-timeout-s", o.map_timeout_s);
  if (!(o.map_timeout_s > 0.0)) {
    throw UsageError("--map-timeout-s: expected a number > 0");
  }
  if (const auto dwa = args.get("dwa")) {
    o.dwa_file = *dwa;
  }
  if (const auto probe = args.get("costmap-probe")) {
    o.costmap_probe = parse_probe_points(*probe);
  }
  return o;
}

}  // namespace amr::tools
