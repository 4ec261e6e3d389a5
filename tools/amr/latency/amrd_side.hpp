#pragma once
// `amr latency --robot amrd`: the receiving robot is a real amrd process.
#include <signal.h>
#include <unistd.h>
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <thread>
#include "amr/comm/dds_ports.hpp"
#include "amr/comm/raw_latency.hpp"
#include "amr/config/costmap_config.hpp"
#include "amr/costmap/costmap_runner.hpp"
#include "amr/costmap/fleet_layer.hpp"
#include "amr/costmap/lane_layer.hpp"
#include "amr/costmap/layered_costmap.hpp"
#include "amr/costmap/map_io.hpp"
#include "amr/costmap/prohibition_layer.hpp"
#include "amr/costmap/region_layer.hpp"
#include "amr/traffic/control_channel.hpp"
#include "amr/traffic/region_client.hpp"
#include "latency/amrd_log.hpp"
#include "latency/probe_layout.hpp"
#include "latency/server_process.hpp"

namespace amr::tools::latency {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

/// `--robot amrd`: the receiving robot is a real amrd process (emulated wheel modules, no
/// lidar), its costmaps on amrd's own threads. Its local snapshots are observed through
/// amrd's --costmap-probe lines (the probe thread's wall-clock read of each new snapshot that
/// changes a probe point's cost), the sources' stamps through an observer participant that
/// only listens (mask stamps, the server's replies to amrd).
class AmrdSide final : public RobotSide {
 public:
  AmrdSide(const Options& o, const config::CommConfig& comm, const fs::path& dir)
      : log_file_(dir / "amrd.log") {
    // The robot.yaml defaults, but: no mlockall (a shared machine), the compose cap asked and
    // the local costmap thread's real-time priority asked (--costmap-rt; control just above).
    std::ofstream(dir / "robot.yaml") << "control: {lock_memory: false}\n"
                                      << "costmap: {max_compose_rate_hz: " << o.compose_rate_hz
                                      << ", rt_priority: " << o.costmap_rt << "}\n";
    std::string points;
    for (int i = 0; i <= kSlots; ++i) {
      const auto p = probe(i);
      points += (i > 0 ? ";" : "") + std::to_string(p.x) + "," + std::to_string(p.y);
    }
    // grant: parked in region lat_0 (it asks for it at once); otherwise where its 10 m local
    // window covers every probe and the parking spot, and none is under its own footprint.
    const core::Vec2 at = o.source == Source::grant ? probe(0) : core::Vec2{5.0, 6.75};
    process_ = std::make_unique<tools::ServerProcess>(
        o.amrd,
        std::vector<std::string>{
            "--config",        (dir / "robot.yaml").string(),
            "--robot",         kRxRobot,
            "--can",           "virtual",
            "--lidar",         "none",
            "--domain",        std::to_string(comm.domain_id),
            "--profile",       "local",
            "--pose",          std::to_string(at.x) + "," + std::to_string(at.y) + ",0",
            "--rt-priority",   std::to_string(o.costmap_rt > 0 ? o.costmap_rt + 1 : 0),
            "--map-timeout-s", "15",
            "--costmap-probe", points},
        log_file_);
    log_ = std::make_unique<tools::ProbeLog>(log_file_);
    auto port = comm::make_dds_robot_port(comm, kObserver);
    if (!port) {
      throw std::runtime_error(port.error().message);
    }
    observer_ = std::move(*port);
    comm::RobotHandlers h;
    h.on_prohibition_mask = [this](const comm::Grid8Sample& m) { mask_stamp_.store(m.stamp_ns); };
    h.on_lane_mask = [this](const comm::Grid16Sample& m) { mask_stamp_.store(m.stamp_ns); };
    h.on_regions = [this](const comm::RegionsSample& r) {
      const std::lock_guard lock(client_mutex_);
      client_.set_regions(r.regions);
      regions_in_ = true;
    };
    h.on_ticket_reply = [this](const traffic::TicketReply& r) {
      if (r.robot_id == kRxRobot && r.status == traffic::ReplyStatus::granted &&
          std::find(r.region_ids.begin(), r.region_ids.end(), region_id(0)) != r.region_ids.end()) {
        grant_stamp_.store(r.stamp_ns, std::memory_order_release);
      }
      std::vector<traffic::Ticket> follow_up;
      {
        const std::lock_guard lock(client_mutex_);
        follow_up = client_.on_reply(r, clock_.now());
      }
      send(follow_up);
    };
    if (auto st = observer_->start(h); !st) {
      throw std::runtime_error(st.error().message);
    }
    // Known to the server as a live robot (it competes for lat_0 in the grant runs).
    (void)observer_->publish_pose({kObserver, {kParked.x, kParked.y, 0.0}, {}, 0.3, wall_ns()});
    const auto deadline = std::chrono::steady_clock::now() + 40s;
    while (!log_->saw("amrd: ready")) {
      if (!process_->running() || std::chrono::steady_clock::now() > deadline) {
        throw std::runtime_error("amrd did not come up:\n" + process_->log_tail());
      }
      std::this_thread::sleep_for(20ms);
    }
  }
  ~AmrdSide() override {
    process_->stop();  // SIGTERM: amrd releases its region and stops its wheels
    observer_.reset();
  }
  AmrdSide(const AmrdSide&) = delete;
  AmrdSide& operator=(const AmrdSide&) = delete;

  std::int64_t wait_for(int lethal, int free, std::chrono::milliseconds timeout) override {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::size_t next = log_->size();
    if (next > 0 && shows(log_->at(next - 1), lethal, free)) {
      return wall_ns();  // already so (as the inline receiver's first poll)
    }
    while (std::chrono::steady_clock::now() < deadline) {
      for (; next < log_->size(); ++next) {
        const auto line = log_->at(next);
        if (shows(line, lethal, free)) {
          return line.wall_ns;
        }
      }
      std::this_thread::sleep_for(200us);
    }
    return -1;
  }
  std::int64_t input_ns() const override { return 0; }  // inside amrd: not observed
  std::int64_t last_mask_stamp() const override { return mask_stamp_.load(); }
  std::size_t probe_lines() const { return log_->size(); }
  /// The server's stamp [ns, wall] on its newest reply granting lat_0 to amrd (0: none).
  std::int64_t grant_stamp() const { return grant_stamp_.load(std::memory_order_acquire); }
  std::string log_tail() const { return process_->log_tail(); }

  /// The observer as a competing robot for lat_0: reserve / release through its own region
  /// client (replies on the observer's listener).
  bool regions_received() const {
    const std::lock_guard lock(client_mutex_);
    return regions_in_;
  }
  void competitor_reserve() {
    std::vector<traffic::Ticket> tickets;
    {
      const std::lock_guard lock(client_mutex_);
      tickets = client_.request(region_id(0), clock_.now());
    }
    send(tickets);
  }
  void competitor_release() {
    std::vector<traffic::Ticket> tickets;
    {
      const std::lock_guard lock(client_mutex_);
      tickets = client_.release_all(clock_.now());
    }
    send(tickets);
  }
  traffic::GrantState competitor_state() const {
    const std::lock_guard lock(client_mutex_);
    return client_.state(region_id(0));
  }

 private:
  void send(const std::vector<traffic::Ticket>& tickets) {
    for (const auto& t : tickets) {
      if (auto st = observer_->send_ticket(t); !st) {
        std::cerr << "amr latency: ticket not sent: " << st.error().message << "\n";
      }
    }
  }
  static bool shows(const tools::ProbeLine& line, int lethal, int free) {
    const auto n = static_cast<int>(line.costs.size());
    if (lethal >= n || free >= n) {
      return false;
    }
    const int a = line.costs[static_cast<std::size_t>(lethal)];
    const int b = line.costs[static_cast<std::size_t>(free)];
    return a >= core::kInscribedCost && b >= 0 && b < core::kInscribedCost;
  }

  fs::path log_file_;
  std::unique_ptr<tools::ServerProcess> process_;
  std::unique_ptr<tools::ProbeLog> log_;
  std::atomic<std::int64_t> mask_stamp_{-1};
  std::atomic<std::int64_t> grant_stamp_{0};
  core::SteadyClock clock_;
  mutable std::mutex client_mutex_;  ///< main thread (requests) and listener (replies) only
  traffic::RegionClient client_{{kObserver, 0, core::from_seconds(1.0)}, {}, 1};
  bool regions_in_ = false;
  std::unique_ptr<comm::RobotPort> observer_;  // last: its listeners use the members above
};

}  // namespace amr::tools::latency
