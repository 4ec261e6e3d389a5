#include "amr/config/ros2_config.hpp"

#include "amr/config/yaml_reader.hpp"

namespace amr::config {
namespace {

constexpr std::string_view kPlaceholder = "{robot}";

bool name_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

/// ROS 2 name tokens: [A-Za-z0-9_]+, not starting with a digit, separated by single '/'.
bool valid_tokens(std::string_view name) {
  if (name.empty()) {
    return false;
  }
  bool token_start = true;
  for (const char c : name) {
    if (c == '/') {
      if (token_start) {
        return false;  // "//" or a leading '/' inside
      }
      token_start = true;
      continue;
    }
    if (!name_char(c) || (token_start && c >= '0' && c <= '9')) {
      return false;
    }
    token_start = false;
  }
  return !token_start;
}

/// A namespace: "" or "/" (the root), else "/a/b" or "a/b" with valid tokens.
bool valid_namespace(std::string_view ns) {
  if (ns.empty() || ns == "/") {
    return true;
  }
  if (ns.front() == '/') {
    ns.remove_prefix(1);
  }
  return valid_tokens(ns);
}

/// "/amr" and below: the face moves our own map and scan there (comm kMovedOwnTopicPrefix).
bool reserved_namespace(std::string_view ns) {
  if (!ns.empty() && ns.front() == '/') {
    ns.remove_prefix(1);
  }
  return ns == "amr" || ns.rfind("amr/", 0) == 0;
}

}  // namespace

std::string expand_robot(const std::string& text, const std::string& robot_id) {
  std::string out;
  out.reserve(text.size() + robot_id.size());
  std::size_t from = 0;
  for (;;) {
    const std::size_t at = text.find(kPlaceholder, from);
    if (at == std::string::npos) {
      out.append(text, from, std::string::npos);
      return out;
    }
    out.append(text, from, at - from).append(robot_id);
    from = at + kPlaceholder.size();
  }
}

void read_section(MapReader& r, Ros2Config& c, bool robot_placeholder_allowed) {
  if (!robot_placeholder_allowed) {
    c.ros_namespace.clear();  // the server's topics sit at the root unless told otherwise
  }
  r.field("enabled", c.enabled).field("namespace", c.ros_namespace).field("map_frame", c.map_frame);
  if (robot_placeholder_allowed) {  // the robot's own topics; unknown keys on the server
    r.field("odom_frame", c.odom_frame)
        .field("base_frame", c.base_frame)
        .field("costmap_rate_hz", c.costmap_rate_hz, in_range(0.0, 100.0))
        .field("tf_rate_hz", c.tf_rate_hz, strictly_between(0.0, 1000.0))
        .field("scan_mount", c.scan_mount);
  }
  const auto placeholder = [&](const char* key, const std::string& value) {
    if (!robot_placeholder_allowed && value.find(kPlaceholder) != std::string::npos) {
      r.report(key,
               "expected no {robot} here (the traffic server is no robot), got \"" + value + "\"");
      return true;
    }
    return false;
  };
  const std::string ns = expand_robot(c.ros_namespace, "robot");
  if (!placeholder("namespace", c.ros_namespace) && reserved_namespace(ns)) {
    r.report("namespace",
             "expected a namespace outside /amr (where the product's own map and scan go while "
             "the ROS 2 face is on), got \"" +
                 c.ros_namespace + "\"");
  } else if (!placeholder("namespace", c.ros_namespace) && !valid_namespace(ns)) {
    r.report("namespace",
             "expected a ROS 2 namespace (\"\", \"/\" or /name/name, names of letters, digits "
             "and '_', not starting with a digit; {robot} for the robot's id), got \"" +
                 c.ros_namespace + "\"");
  }
  const std::pair<const char*, const std::string*> frames[] = {
      {"map_frame", &c.map_frame}, {"odom_frame", &c.odom_frame}, {"base_frame", &c.base_frame}};
  for (const auto& [key, value] : frames) {
    if (!robot_placeholder_allowed && std::string_view(key) != "map_frame") {
      continue;
    }
    if (!placeholder(key, *value) && !valid_tokens(expand_robot(*value, "robot"))) {
      r.report(key,
               "expected a tf2 frame id (names of letters, digits and '_' separated by '/', no "
               "leading '/'; {robot} for the robot's id), got \"" +
                   *value + "\"");
    }
  }
  for (const double v : c.scan_mount) {
    if (!std::isfinite(v)) {
      r.report("scan_mount", "expected [x, y, yaw] as finite numbers [m, m, rad]");
      break;
    }
  }
  r.finish();
}

}  // namespace amr::config
