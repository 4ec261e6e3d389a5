#include "amr/traffic/traffic_config.hpp"

#include <cstdlib>

#include "amr/config/yaml_reader.hpp"

namespace amr::traffic {

std::filesystem::path default_control_socket() {
  const char* runtime = std::getenv("XDG_RUNTIME_DIR");
  const std::filesystem::path dir = runtime != nullptr && *runtime != '\0' ? runtime : "/tmp";
  return dir / "amr-traffic-server.sock";
}

TrafficConfig load_traffic_config(const std::filesystem::path& path) {
  const YAML::Node root = config::load_yaml_file(path);
  config::IssueSink sink(path.string());
  config::MapReader r(root, "", sink);
  TrafficConfig c;
  {
    config::MapReader comm = r.section("comm");
    config::read_section(comm, c.comm, config::CommSide::server);
  }
  std::string map, prohibition, lane, regions, journal, socket;
  r.field("map", map)
      .field("prohibition_mask", prohibition)
      .field("lane_mask", lane)
      .field("regions", regions)
      .field("robot_radius_m", c.robot_radius_m, config::greater_than(0.0))
      .field("robots", c.robots)
      .field("journal", journal)
      .field("relay_rate_hz", c.relay_rate_hz, config::strictly_between(0.0, 1000.0))
      .field("relay_on_pose", c.relay_on_pose)
      .field("relay_max_rate_hz", c.relay_max_rate_hz, config::at_least(0.0))
      .field("relay_radius_m", c.relay_radius_m, config::at_least(0.0))
      .field("region_state_max_rate_hz", c.region_state_max_rate_hz, config::at_least(0.0))
      .field("ticket_reply_per_robot", c.ticket_reply_per_robot)
      .field("control_socket", socket)
      .field("nice", c.nice, config::in_range(-20, 19));
  {
    config::MapReader arb = r.section("arbiter");
    arb.field("ageing_per_s", c.arbiter.ageing_per_s, config::at_least(0.0));
    arb.field("contention_window_s", c.arbiter.contention_window_s, config::at_least(0.0));
    arb.field("restart_grace_s", c.arbiter.restart_grace_s, config::at_least(0.0));
    arb.field("max_waited_s", c.arbiter.max_waited_s, config::at_least(0.0));
    arb.finish();
  }
  std::string token_file;
  {
    config::MapReader d = r.section("dashboard");
    d.field("address", c.dashboard.address)
        .field("rate_hz", c.dashboard.rate_hz, config::strictly_between(0.0, 100.0))
        .field("operator_actions", c.dashboard.operator_actions)
        .field("token", c.dashboard.token)
        .field("token_file", token_file);
    if (c.dashboard.address.rfind(':') == std::string::npos) {
      d.report("address", "expected HOST:PORT, got \"" + c.dashboard.address + "\"");
    }
    if (c.dashboard.operator_actions && token_file.empty() && c.dashboard.token.size() < 16) {
      d.report("token",
               "expected a token of at least 16 characters (or token_file) when "
               "operator_actions is on, got " +
                   std::to_string(c.dashboard.token.size()));
    }
    d.finish();
  }
  for (std::size_t i = 0; i < c.robots.size(); ++i) {
    const std::string& id = c.robots[i];
    bool ok = !id.empty() && !(id[0] >= '0' && id[0] <= '9');
    for (const char ch : id) {
      ok = ok && ((ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') ||
                  (ch >= '0' && ch <= '9') || ch == '_');
    }
    if (!ok) {
      r.report("robots", "expected robot ids of [A-Za-z_][A-Za-z0-9_]*, got \"" + id + "\"");
    }
  }
  r.finish();
  sink.throw_if_any();
  const std::filesystem::path base = path.parent_path();
  auto resolve = [&](const std::string& p) -> std::filesystem::path {
    if (p.empty()) {
      return {};
    }
    const std::filesystem::path fp(p);
    return fp.is_absolute() ? fp : (base / fp).lexically_normal();
  };
  c.map = resolve(map);
  c.prohibition_mask = resolve(prohibition);
  c.lane_mask = resolve(lane);
  c.regions = resolve(regions);
  c.journal = resolve(journal);
  c.dashboard.token_file = resolve(token_file);
  c.control_socket = socket.empty() ? default_control_socket() : resolve(socket);
  return c;
}

}  // namespace amr::traffic
