#include "amr/sim/launch_files.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <set>
#include <sstream>

#include "amr/config/config_error.hpp"
#include "amr/config/robot_config.hpp"
#include "amr/traffic/traffic_config.hpp"

namespace amr::sim {
namespace {

core::Error io_error(const std::filesystem::path& file, const std::string& what) {
  return core::Error{core::ErrorCode::io_error, file.string() + ": " + what};
}

core::Status write_text(const std::filesystem::path& file, const std::string& text) {
  std::ofstream out(file);
  out << text;
  out.close();
  if (!out) {
    return io_error(file, "cannot write");
  }
  return {};
}

std::string emit(const YAML::Node& node, const std::string& header) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << node;
  return header + out.c_str() + "\n";
}

std::string number(double v) {
  std::ostringstream o;
  o.precision(10);
  o << v;
  return o.str();
}

YAML::Node regions_yaml(const std::vector<core::Region>& regions) {
  YAML::Node list(YAML::NodeType::Sequence);
  for (const core::Region& r : regions) {
    YAML::Node n;
    n["id"] = r.id;
    YAML::Node polygon(YAML::NodeType::Sequence);
    for (const core::Vec2& v : r.hull.vertices()) {
      YAML::Node p(YAML::NodeType::Sequence);
      p.push_back(v.x);
      p.push_back(v.y);
      p.SetStyle(YAML::EmitterStyle::Flow);
      polygon.push_back(p);
    }
    n["polygon"] = polygon;
    n["margin"] = r.margin_m;
    if (!r.wait_points.empty()) {
      YAML::Node waits(YAML::NodeType::Sequence);
      for (const core::Vec2& w : r.wait_points) {
        YAML::Node p(YAML::NodeType::Sequence);
        p.push_back(w.x);
        p.push_back(w.y);
        p.SetStyle(YAML::EmitterStyle::Flow);
        waits.push_back(p);
      }
      n["wait_points"] = waits;
    }
    list.push_back(n);
  }
  return list;
}

// Sections merge key by key; anything else the overlay gives replaces what was there.
void merge_over(YAML::Node base, const YAML::Node& overlay) {
  for (const auto& kv : overlay) {
    const std::string key = kv.first.as<std::string>();
    if (kv.second.IsMap() && base[key].IsMap()) {
      merge_over(base[key], kv.second);
    } else {
      base[key] = kv.second;
    }
  }
}

// Reads a file back with the loader its process will use: a launch that cannot start fails
// here, with the loader's own message.
template <class Load>
core::Status check_loads(const std::filesystem::path& file, Load load) {
  try {
    load(file);
  } catch (const config::ConfigError& e) {
    return core::Error{core::ErrorCode::invalid_argument, e.what()};
  }
  return {};
}

bool ros2_face_on(const YAML::Node& robot_yaml) {
  if (!robot_yaml.IsMap() || !robot_yaml["comm"].IsMap() || !robot_yaml["comm"]["ros2"].IsMap()) {
    return false;
  }
  const YAML::Node on = robot_yaml["comm"]["ros2"]["enabled"];
  return on.IsScalar() && on.as<bool>(false);
}

// The comm section a process's YAML gets: the domain, the profile, and for "network" its
// addresses as a list.
void write_comm(YAML::Node node, int domain_id, const config::CommConfig& comm) {
  node["domain_id"] = domain_id;
  node["transport"] = comm.transport;
  if (!comm.interfaces.empty()) {
    YAML::Node list(YAML::NodeType::Sequence);
    for (const std::string& i : comm.interfaces) {
      list.push_back(i);
    }
    list.SetStyle(YAML::EmitterStyle::Flow);
    node["interfaces"] = list;
  }
}

}  // namespace

core::Result<config::CommConfig> launch_comm(const LaunchOptions& options, bool server) {
  config::CommConfig c;
  c.domain_id = options.domain_id;
  c.transport = options.transport;
  if (options.transport == "local") {
    if (!options.interfaces.empty() || !options.server_interfaces.empty()) {
      return core::Error{core::ErrorCode::invalid_argument,
                         "transport local: interfaces are for transport network only"};
    }
    return c;
  }
  if (options.transport != "network") {
    return core::Error{core::ErrorCode::invalid_argument,
                       "transport: expected local or network, got \"" + options.transport + "\""};
  }
  if (options.interfaces.empty()) {
    return core::Error{core::ErrorCode::invalid_argument,
                       "transport network: expected the robots' IPv4 addresses (interfaces)"};
  }
  c.interfaces =
      server && !options.server_interfaces.empty() ? options.server_interfaces : options.interfaces;
  return c;
}

core::Result<std::map<std::string, std::string>> parse_can_map(const std::string& text,
                                                               const Scenario& scenario) {
  std::map<std::string, std::string> map;
  std::set<std::string> ids;
  for (const ScenarioRobot& r : scenario.robots) {
    ids.insert(r.id);
  }
  if (text.empty()) {
    for (std::size_t i = 0; i < scenario.robots.size(); ++i) {
      map[scenario.robots[i].id] = "vcan" + std::to_string(i);
    }
    return map;
  }
  std::istringstream in(text);
  for (std::string entry; std::getline(in, entry, ',');) {
    const auto eq = entry.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == entry.size()) {
      return core::Error{core::ErrorCode::invalid_argument,
                         "--can: expected ROBOT=INTERFACE, got \"" + entry + "\""};
    }
    const std::string id = entry.substr(0, eq);
    if (!ids.contains(id)) {
      return core::Error{core::ErrorCode::invalid_argument,
                         "--can: \"" + id + "\" is not a robot of scenario " + scenario.name};
    }
    if (!map.emplace(id, entry.substr(eq + 1)).second) {
      return core::Error{core::ErrorCode::invalid_argument,
                         "--can: robot \"" + id + "\" given twice"};
    }
  }
  for (const std::string& id : ids) {
    if (!map.contains(id)) {
      return core::Error{core::ErrorCode::invalid_argument,
                         "--can: no interface for robot \"" + id + "\""};
    }
  }
  return map;
}

core::Result<Launch> write_launch_files(const Scenario& scenario, const LaunchOptions& options) {
  std::error_code ec;
  std::filesystem::create_directories(options.dir, ec);
  if (ec) {
    return io_error(options.dir, "cannot create: " + ec.message());
  }
  const std::filesystem::path dir = std::filesystem::absolute(options.dir);
  const auto server_comm = launch_comm(options, true);
  const auto robot_comm = launch_comm(options, false);
  if (!server_comm || !robot_comm) {
    return server_comm ? robot_comm.error() : server_comm.error();
  }
  Launch launch;
  YAML::Node overlay;
  if (!options.robot_overlay.empty()) {
    try {
      overlay = YAML::LoadFile(options.robot_overlay.string());
    } catch (const YAML::Exception& e) {
      return io_error(options.robot_overlay, std::string("cannot read: ") + e.what());
    }
    if (!overlay.IsMap()) {
      return io_error(options.robot_overlay, "expected a map of robot.yaml sections");
    }
  }

  // The traffic server: the scenario's files, the relay event-driven as on a real site.
  YAML::Node traffic;
  write_comm(traffic["comm"], options.domain_id, *server_comm);
  traffic["map"] = std::filesystem::absolute(scenario.map).string();
  if (scenario.prohibition_mask) {
    traffic["prohibition_mask"] = std::filesystem::absolute(*scenario.prohibition_mask).string();
  }
  if (scenario.lane_mask) {
    traffic["lane_mask"] = std::filesystem::absolute(*scenario.lane_mask).string();
  }
  if (!scenario.regions.empty()) {
    const auto regions_file = dir / "regions.yaml";
    if (auto s = write_text(regions_file,
                            emit(regions_yaml(scenario.regions),
                                 "# Regions of scenario " + scenario.name + " (amr sim).\n"));
        !s) {
      return s.error();
    }
    traffic["regions"] = regions_file.string();
  }
  if (!scenario.robots.empty()) {
    traffic["robot_radius_m"] = scenario.robots.front().radius_m;
  }
  YAML::Node robots(YAML::NodeType::Sequence);
  for (const ScenarioRobot& r : scenario.robots) {
    robots.push_back(r.id);
  }
  traffic["robots"] = robots;
  traffic["arbiter"]["contention_window_s"] = kScenarioContentionWindowS;
  // sockaddr_un holds 108 bytes: a deep output folder keeps the server's default socket.
  const auto socket = dir / "traffic.sock";
  if (socket.string().size() < 100) {
    traffic["control_socket"] = socket.string();
  }
  launch.traffic_config = dir / "traffic.yaml";
  if (auto s = write_text(launch.traffic_config,
                          emit(traffic, "# amr-traffic-server for scenario " + scenario.name +
                                            " (written by amr sim --world-only).\n"));
      !s) {
    return s.error();
  }
  if (auto s = check_loads(launch.traffic_config,
                           [](const auto& f) { (void)traffic::load_traffic_config(f); });
      !s) {
    return s.error();
  }
  launch.server_argv = {"amr-traffic-server", "--config", launch.traffic_config.string()};

  for (const ScenarioRobot& r : scenario.robots) {
    const auto can = options.can.find(r.id);
    if (can == options.can.end()) {
      return core::Error{core::ErrorCode::invalid_argument,
                         "no CAN interface given for robot \"" + r.id + "\""};
    }
    YAML::Node cfg(YAML::NodeType::Map);
    if (!r.config.empty()) {
      try {
        cfg = YAML::LoadFile(r.config.string());
      } catch (const YAML::Exception& e) {
        return io_error(r.config, std::string("cannot read: ") + e.what());
      }
      if (!cfg.IsMap()) {
        return io_error(r.config, "expected a map of sections");
      }
    }
    if (overlay.IsMap()) {
      merge_over(cfg, overlay);
    }
    // The world and the server written here speak our own map and scan names only: a robot
    // with the ROS 2 face would look for them under /amr and never start.
    if (ros2_face_on(cfg)) {
      return io_error(ros2_face_on(overlay) ? options.robot_overlay : r.config,
                      "comm.ros2.enabled: the world-only simulator runs without the ROS 2 face "
                      "(turn it off for `amr sim --world-only`)");
    }
    cfg["can"]["interface"] = can->second;
    write_comm(cfg["comm"], options.domain_id, *robot_comm);
    YAML::Node layers(YAML::NodeType::Sequence);
    for (const std::string& l : scenario.layers) {
      layers.push_back(l);
    }
    layers.SetStyle(YAML::EmitterStyle::Flow);
    cfg["costmap"]["layers"] = layers;
    cfg["costmap"]["robot_radius_m"] = r.radius_m;
    RobotLaunch rl;
    rl.id = r.id;
    rl.can_interface = can->second;
    rl.config = dir / (r.id + ".yaml");
    std::string from = r.config.empty() ? "built-in defaults" : r.config.string();
    if (!options.robot_overlay.empty()) {
      from += " (overlaid with " + options.robot_overlay.string() + ")";
    }
    if (auto s = write_text(rl.config,
                            emit(cfg, "# " + r.id + " in scenario " + scenario.name + ": " + from +
                                          " with the scenario's layers, radius, CAN "
                                          "interface and domain.\n"));
        !s) {
      return s.error();
    }
    if (auto s = check_loads(rl.config, [](const auto& f) { (void)config::load_robot_config(f); });
        !s) {
      return s.error();
    }
    rl.argv = {"amrd",
               "--config",
               rl.config.string(),
               "--robot",
               r.id,
               "--can",
               rl.can_interface,
               "--lidar",
               "topic",
               "--pose",
               number(r.start.x) + "," + number(r.start.y) + "," + number(r.start.yaw),
               "--priority",
               std::to_string(r.priority)};
    launch.robots.push_back(std::move(rl));
  }

  std::string commands;
  const auto line = [&commands](const std::vector<std::string>& argv) {
    for (std::size_t i = 0; i < argv.size(); ++i) {
      commands += (i ? " " : "") + argv[i];
    }
    commands += "\n";
  };
  line(launch.server_argv);
  for (const RobotLaunch& r : launch.robots) {
    line(r.argv);
  }
  launch.commands = dir / "commands.txt";
  if (auto s = write_text(launch.commands, commands); !s) {
    return s.error();
  }
  return launch;
}

}  // namespace amr::sim
