// amr-traffic-server --config config/traffic.yaml
#include <sys/resource.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <iostream>
#include <string>

#include "amr/comm/dds_ports.hpp"
#include "amr/comm/participant.hpp"
#include "amr/config/config_error.hpp"
#include "amr/config/regions_config.hpp"
#include "amr/costmap/map_io.hpp"
#include "amr/traffic/control_channel.hpp"
#include "server_node.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
volatile std::sig_atomic_t g_reload = 0;

extern "C" void on_signal(int sig) {
  if (sig == SIGHUP) {
    g_reload = 1;
  } else {
    g_stop = 1;
  }
}

constexpr const char* kUsage =
    "usage: amr-traffic-server --config FILE [--log-tickets]\n"
    "  Publishes map, masks and regions, relays poses, grants regions by ticket.\n"
    "  --log-tickets: one stderr line per ticket and per timed grant, with the server's time.\n"
    "  SIGHUP or `amr ctl reload` republishes changed files.\n";

}  // namespace

int main(int argc, char** argv) {
  std::string config_path;
  bool log_tickets = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--config" && i + 1 < argc) {
      config_path = argv[++i];
    } else if (a.rfind("--config=", 0) == 0) {
      config_path = a.substr(9);
    } else if (a == "--log-tickets") {
      log_tickets = true;
    } else if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    } else {
      std::cerr << "amr-traffic-server: unknown argument " << a << "\n" << kUsage;
      return 2;
    }
  }
  if (config_path.empty()) {
    std::cerr << kUsage;
    return 2;
  }
  try {
    const auto config = amr::traffic::load_traffic_config(config_path);
    // Before any DDS thread exists: on Linux the nice value is per thread and inherited.
    if (config.nice != 0 && ::setpriority(PRIO_PROCESS, 0, config.nice) != 0) {
      std::cerr << "amr-traffic-server: " << config_path << ": nice " << config.nice << " refused ("
                << std::strerror(errno) << "; below 0 needs root or CAP_SYS_NICE): running at nice "
                << ::getpriority(PRIO_PROCESS, 0) << "\n";
    }
    amr::traffic::MapSources sources;
    const double margin = amr::core::default_region_margin_m(config.robot_radius_m);
    sources.regions =
        [margin](
            const std::filesystem::path& p) -> amr::core::Result<std::vector<amr::core::Region>> {
      try {
        return amr::config::load_regions_file(p, margin);
      } catch (const amr::config::ConfigError& e) {
        return amr::core::make_error(amr::core::ErrorCode::parse_error, e.what());
      }
    };
    // Map and mask images, read exactly as Nav2's map_server reads them.
    sources.grid8 =
        [](const std::filesystem::path& p) -> amr::core::Result<amr::core::Grid<std::uint8_t>> {
      auto loaded = amr::costmap::load_map(p);
      if (!loaded) {
        return loaded.error();
      }
      return std::move(loaded->costs);
    };
    sources.grid16 = [](const std::filesystem::path& p) { return amr::costmap::load_lane_mask(p); };
    auto port =
        amr::comm::make_dds_server_port(config.comm, "amr_traffic_server",
                                        /*own_ticket_replies=*/config.ticket_reply_per_robot);
    if (!port) {
      std::cerr << "amr-traffic-server: " << port.error().message << "\n";
      return 1;
    }
    amr::core::SteadyClock clock;
    amr::tools::TrafficServerNode node(config, sources, **port, clock);
    node.set_log_tickets(log_tickets);
    node.set_tickets_first(true);  // no lockstep here: a ticket does not wait behind poses
    if (auto s = node.start(); !s) {
      std::cerr << "amr-traffic-server: " << s.error().message << "\n";
      return 1;
    }
    auto control = amr::traffic::ControlServer::open(config.control_socket);
    if (!control) {
      std::cerr << "amr-traffic-server: " << control.error().message << "\n";
      return 1;
    }
    std::signal(SIGHUP, on_signal);
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    const auto comm = amr::comm::effective_comm_config(config.comm);
    std::cerr << "amr-traffic-server: domain " << config.comm.domain_id << ", control "
              << config.control_socket.string()
              << (comm.secure ? ", DDS Security on (keystore " + comm.keystore + ")" : "") << "\n";
    // The loop sleeps until a DDS event (the node's eventfd), an `amr ctl` request, or the
    // next timer (relay heartbeat, arbiter windows, at most 5 ms away).
    while (g_stop == 0) {
      control->poll(
          node.idle_timeout(std::chrono::milliseconds(5)),
          [&](const std::string& request) { return node.control(request); }, node.wake_fd());
      if (g_reload != 0) {
        g_reload = 0;
        std::cerr << node.reload();
      }
      node.process_events();
      node.tick();
    }
    return 0;
  } catch (const amr::config::ConfigError& e) {
    std::cerr << "amr-traffic-server: " << e.what() << "\n";
    return 1;
  }
}
