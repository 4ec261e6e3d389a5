// A robot-side process for the multi-process tests: a real DDS robot port and RegionClient.
//   robot_process --domain D --id ID [--priority P] --mode drive|hold|listen
//                 [--from X] [--to X] [--y Y] [--speed V]
// drive: moves along y = Y from X=from to X=to (stopping at a region's hull until granted);
// hold:  drives to `to` and stays there; listen: only reports what arrives.
// Prints one event per line (flushed): "granted R", "entered R", "left R", "fleet ID alive|lost",
// "grid map|mask|lane V WxH SUM", "regions N", "server present|absent", "done".
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <mutex>
#include <string>
#include <thread>

#include "amr/comm/dds_ports.hpp"
#include "amr/traffic/region_client.hpp"

namespace {

std::mutex g_out;
void say(const std::string& line) {
  std::lock_guard lock(g_out);
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

template <class T>
std::uint64_t checksum(const amr::core::Grid<T>& g) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const T v : g.cells()) {
    h = (h ^ static_cast<std::uint64_t>(v)) * 1099511628211ULL;
  }
  return h;
}

template <class T>
std::string describe(const char* what, const amr::comm::GridSample<T>& s) {
  return std::string("grid ") + what + " " + std::to_string(s.version) + " " +
         std::to_string(s.grid.width()) + "x" + std::to_string(s.grid.height()) + " " +
         std::to_string(checksum(s.grid));
}

}  // namespace

int main(int argc, char** argv) {
  std::map<std::string, std::string> opt;
  for (int i = 1; i + 1 < argc; i += 2) {
    opt[std::string(argv[i]).substr(2)] = argv[i + 1];
  }
  amr::config::CommConfig comm;
  comm.domain_id = std::stoi(opt["domain"]);
  const std::string id = opt["id"];
  const std::string mode = opt.count("mode") ? opt["mode"] : "listen";
  const int priority = opt.count("priority") ? std::stoi(opt["priority"]) : 0;
  double x = opt.count("from") ? std::stod(opt["from"]) : 0.0;
  const double to = opt.count("to") ? std::stod(opt["to"]) : x;
  const double y = opt.count("y") ? std::stod(opt["y"]) : 0.0;
  const double speed = opt.count("speed") ? std::stod(opt["speed"]) : 1.0;

  auto port_result = amr::comm::make_dds_robot_port(comm, id);
  if (!port_result) {
    std::fprintf(stderr, "robot_process: %s\n", port_result.error().message.c_str());
    return 1;
  }
  auto& port = **port_result;
  const auto session =
      static_cast<std::uint64_t>(std::chrono::system_clock::now().time_since_epoch().count());
  amr::traffic::RegionClient client({id, priority, std::chrono::milliseconds(500)}, {}, session);
  std::mutex client_mutex;  // listener threads and the main loop share the client
  std::vector<amr::core::Region> regions;
  std::atomic<bool> have_regions{false};
  amr::core::SteadyClock clock;

  auto send_all = [&](const std::vector<amr::traffic::Ticket>& tickets) {
    for (const auto& t : tickets) {
      (void)port.send_ticket(t);
    }
  };
  amr::comm::RobotHandlers h;
  h.on_map = [](const amr::comm::Grid8Sample& g) { say(describe("map", g)); };
  h.on_prohibition_mask = [](const amr::comm::Grid8Sample& g) { say(describe("mask", g)); };
  h.on_lane_mask = [](const amr::comm::Grid16Sample& g) { say(describe("lane", g)); };
  h.on_regions = [&](const amr::comm::RegionsSample& r) {
    std::lock_guard lock(client_mutex);
    client.set_regions(r.regions);
    regions = r.regions;
    have_regions = true;
    say("regions " + std::to_string(r.regions.size()));
  };
  h.on_multi_robot = [&](const std::vector<amr::comm::FleetEntry>& fleet) {
    for (const auto& e : fleet) {
      if (e.pose.robot_id != id) {
        say("fleet " + e.pose.robot_id + (e.alive ? " alive" : " lost"));
      }
    }
  };
  h.on_ticket_reply = [&](const amr::traffic::TicketReply& r) {
    if (r.robot_id != id) {
      say("reply to " + r.robot_id);  // on /ticket_reply, which every robot reads
    }
    std::lock_guard lock(client_mutex);
    send_all(client.on_reply(r, clock.now()));
  };
  h.on_region_state = [&](const std::vector<amr::traffic::RegionStatus>& s) {
    std::lock_guard lock(client_mutex);
    send_all(client.on_region_state(s, clock.now()));
  };
  h.on_server_presence = [&](bool present) {
    say(present ? "server present" : "server absent");
    if (present) {
      std::lock_guard lock(client_mutex);
      send_all(client.on_server_restarted(clock.now()));
    }
  };
  if (auto s = port.start(h); !s) {
    std::fprintf(stderr, "robot_process: %s\n", s.error().message.c_str());
    return 1;
  }

  std::map<std::string, bool> inside;
  std::map<std::string, amr::traffic::GrantState> last_state;
  bool done = false;
  const auto period = std::chrono::milliseconds(50);
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(period);
    if (mode == "listen") {
      continue;
    }
    if (have_regions) {
      std::lock_guard lock(client_mutex);
      const double step = (to > x ? 1.0 : -1.0) * speed * 0.05;
      double next = std::abs(to - x) <= std::abs(step) ? to : x + step;
      for (const auto& region : regions) {
        const bool entering = !region.contains({x, y}) && region.contains({next, y});
        if (entering && !client.may_enter(region.id)) {
          next = x;  // wait at the hull until granted
        }
      }
      x = next;
      send_all(client.update({x, y}, clock.now()));
      for (const auto& region : regions) {
        const bool in = region.contains({x, y});
        if (in != inside[region.id]) {
          say(std::string(in ? "entered " : "left ") + region.id);
          inside[region.id] = in;
        }
      }
      bool idle = true;
      for (const auto& [rid, state] : client.grant_states()) {
        if (state != last_state[rid] && state == amr::traffic::GrantState::granted) {
          say("granted " + rid);
        }
        last_state[rid] = state;
        idle = idle && state == amr::traffic::GrantState::outside;
      }
      if (!done && mode == "drive" && x == to && idle) {
        done = true;
        say("done");
      }
    }
    (void)port.publish_pose({id,
                             {x, y, 0.0},
                             {speed, 0.0},
                             0.3,
                             std::chrono::system_clock::now().time_since_epoch().count()});
  }
  return 0;
}
