// amr dashboard --config traffic.yaml: the site's live dashboard in the browser.
#include <csignal>
#include <fstream>
#include <iostream>
#include <thread>

#include "amr/comm/dds_ports.hpp"
#include "amr/comm/participant.hpp"
#include "amr/comm/robot_ops.hpp"
#include "amr/config/config_error.hpp"
#include "amr/dashboard/live_dashboard.hpp"
#include "amr/traffic/traffic_config.hpp"
#include "args.hpp"
#include "command_registry.hpp"

namespace amr {
namespace {

constexpr const char* kUsage =
    "usage: amr dashboard --config TRAFFIC_YAML [--address HOST:PORT] [--web-root DIR]\n"
    "  Serves the site's live dashboard (docs/dashboard.md): map, masks, regions with holder\n"
    "  and queue, every robot with its state, plan, localization and faults, and events.\n"
    "  It joins the server's DDS domain as a reader; the traffic server is not touched.\n"
    "  --config: the traffic server's traffic.yaml (domain, control socket, dashboard:).\n"
    "  --address: overrides dashboard.address (default 127.0.0.1:8080; port 0 = any free).\n"
    "  --web-root: the page's files (default <bin>/../share/amr/dashboard).\n"
    "  Operator actions (release a lost robot's region, click a goal) only with\n"
    "  dashboard.operator_actions: true and the token in the browser.\n";

volatile std::sig_atomic_t g_stop = 0;
extern "C" void on_stop(int /*sig*/) {
  g_stop = 1;
}

/// The token of traffic.yaml's dashboard section: token_file's first line, else token.
core::Result<std::string> load_token(const traffic::DashboardConfig& d,
                                     const std::string& config_path) {
  if (d.token_file.empty()) {
    return d.token;
  }
  std::ifstream in(d.token_file);
  std::string token;
  if (!in || !std::getline(in, token)) {
    return core::make_error(
        core::ErrorCode::not_found,
        config_path + ": dashboard.token_file: cannot read " + d.token_file.string());
  }
  while (!token.empty() && (token.back() == '\r' || token.back() == ' ')) {
    token.pop_back();
  }
  if (token.size() < 16) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            config_path + ": dashboard.token_file: " + d.token_file.string() +
                                ": expected a token of at least 16 characters, got " +
                                std::to_string(token.size()));
  }
  return token;
}

int run_dashboard(std::span<const std::string> argv) {
  const tools::Args args(argv, {"config", "address", "web-root"}, {});
  const std::string config_path = args.required("config");
  traffic::TrafficConfig config;
  try {
    config = traffic::load_traffic_config(config_path);
  } catch (const config::ConfigError& e) {
    std::cerr << "amr dashboard: " << e.what() << "\n";
    return 1;
  }
  const auto address = dashboard::parse_address(
      args.get_or("address", config.dashboard.address),
      args.get("address") ? "--address" : config_path + ": dashboard.address");
  if (!address) {
    std::cerr << "amr dashboard: " << address.error().message << "\n";
    return 2;
  }
  if (comm::effective_comm_config(config.comm).secure) {
    std::cerr << "amr dashboard: " << config_path
              << ": comm.secure is on, and the dashboard has no DDS Security identity of its "
                 "own yet: on a secure site use `amr ctl status` (docs/dashboard.md)\n";
    return 1;
  }
  auto token = config.dashboard.operator_actions ? load_token(config.dashboard, config_path)
                                                 : core::Result<std::string>(std::string());
  if (!token) {
    std::cerr << "amr dashboard: " << token.error().message << "\n";
    return 1;
  }
  auto site = comm::make_dds_site_port(config.comm, "amr_dashboard");
  auto operators = site ? comm::make_dds_operator_port(config.comm, "amr_dashboard_operator")
                        : core::Result<std::unique_ptr<comm::OperatorPort>>(site.error());
  if (!site || !operators) {
    std::cerr << "amr dashboard: " << (!site ? site.error() : operators.error()).message << "\n";
    return 1;
  }
  dashboard::HttpOptions http;
  http.host = address->first;
  http.port = address->second;
  http.rate_hz = config.dashboard.rate_hz;
  http.web_root = args.get_or("web-root", dashboard::default_web_root().string());
  http.operator_actions = config.dashboard.operator_actions;
  http.token = *token;
  dashboard::LiveDashboard live(std::move(*site), std::move(*operators), http,
                                config.control_socket);
  if (auto ok = live.start(); !ok) {
    std::cerr << "amr dashboard: " << ok.error().message << "\n";
    return 1;
  }
  std::signal(SIGINT, on_stop);
  std::signal(SIGTERM, on_stop);
  std::cerr << "amr dashboard: " << live.url() << " (domain " << config.comm.domain_id
            << ", operator actions " << (http.operator_actions ? "on" : "off") << ")" << std::endl;
  while (g_stop == 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return 0;
}

}  // namespace
}  // namespace amr

AMR_REGISTER_COMMAND(dashboard, "the site's live dashboard in the browser (HTTP)", amr::kUsage,
                     amr::run_dashboard);
