#pragma once
// `amr latency`: the receiving robot built in this process (a RobotPort feeding one layer).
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

/// The robot side: a DDS robot port feeding one costmap layer, composed by the real
/// CostmapRunner; the main thread plays the planner and polls for new snapshots.
class Receiver final : public RobotSide {
 public:
  Receiver(const Options& o, const config::CommConfig& comm)
      : costmap_({window_geometry(), false, kRxRobot}) {
    const auto g = window_geometry();
    switch (o.source) {
      case Source::pose:
        fleet_ = &costmap_.add_layer<costmap::FleetLayer>(0.5, 3.0, 30.0);
        break;
      case Source::mask:
        prohibition_ = &costmap_.add_layer<costmap::ProhibitionLayer>(core::kLethalCost);
        prohibition_->set_reference_geometry(g);
        break;
      case Source::lane:
        lane_ = &costmap_.add_layer<costmap::LaneLayer>(core::LaneRule{}, 0.05);
        lane_->set_reference_geometry(g);
        break;
      case Source::grant:
        region_ = &costmap_.add_layer<costmap::RegionLayer>();
        break;
    }
    // This robot parks in a corner heading along +x (the lane layer reads its yaw).
    (void)costmap_.set_robot_pose({kParked.x, kParked.y, 0.0}, 0.3, clock_.now());
    auto port = comm::make_dds_robot_port(comm, kRxRobot);
    if (!port) {
      throw std::runtime_error(port.error().message);
    }
    port_ = std::move(*port);
    comm::RobotHandlers h;
    h.on_multi_robot = [this](const std::vector<comm::FleetEntry>& fleet) {
      for (const auto& e : fleet) {
        if (fleet_ == nullptr || e.pose.robot_id != kTxRobot ||
            e.pose.stamp_ns == last_pose_stamp_) {
          continue;  // the relay republishes unchanged poses every tick
        }
        last_pose_stamp_ = e.pose.stamp_ns;
        mark_input();
        (void)fleet_->set_robot_pose(
            {costmap::RobotId::from(e.pose.robot_id), e.pose.pose, e.pose.radius_m, clock_.now()});
      }
    };
    h.on_prohibition_mask = [this](const comm::Grid8Sample& m) {
      if (prohibition_ != nullptr) {
        note_stamp(m.stamp_ns);
        if (auto s = prohibition_->set_mask(m.grid, clock_.now()); !s) {
          std::cerr << "amr latency: prohibition mask rejected: " << s.error().message << "\n";
        }
      }
    };
    h.on_lane_mask = [this](const comm::Grid16Sample& m) {
      if (lane_ != nullptr) {
        note_stamp(m.stamp_ns);
        if (auto s = lane_->set_lanes(m.grid, clock_.now()); !s) {
          std::cerr << "amr latency: lane mask rejected: " << s.error().message << "\n";
        }
      }
    };
    h.on_regions = [this](const comm::RegionsSample& r) {
      if (region_ == nullptr) {
        return;
      }
      if (auto s = region_->set_regions(r.regions, clock_.now()); !s) {
        std::cerr << "amr latency: regions rejected: " << s.error().message << "\n";
        return;
      }
      {
        std::lock_guard lock(client_mutex_);
        client_.set_regions(r.regions);
      }
      regions_in_.store(true, std::memory_order_release);
    };
    h.on_ticket_reply = [this](const traffic::TicketReply& r) { on_reply(r); };
    h.on_rejected = [](const comm::Rejection& r) {
      std::cerr << "amr latency: rejected on " << comm::ros_name(r.topic) << ": " << r.reason
                << "\n";
    };
    if (auto s = port_->start(h); !s) {
      throw std::runtime_error(s.error().message);
    }
    const config::CostmapConfig defaults;
    runner_ = std::make_unique<costmap::CostmapRunner>(costmap_, clock_, o.compose_rate_hz,
                                                       defaults.tick_rate_hz);
    runner_->start();
  }
  ~Receiver() {
    runner_->stop();
    port_.reset();  // its listeners use the layers
  }
  Receiver(const Receiver&) = delete;
  Receiver& operator=(const Receiver&) = delete;

  /// Polls the newest snapshot (as a planner would) until it shows probe `lethal` lethal and
  /// probe `free` free; returns the wall time [ns] it was seen, or -1 after `timeout`.
  std::int64_t wait_for(int lethal, int free, std::chrono::milliseconds timeout) override {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    std::uint64_t seen = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      if (costmap_.snapshots().latest_version() != seen) {
        const auto snapshot = costmap_.acquire();
        seen = snapshot->version();
        if (shows(*snapshot, lethal, free)) {
          return wall_ns();
        }
      }
      std::this_thread::sleep_for(50us);
    }
    return -1;
  }
  bool regions_received() const { return regions_in_.load(std::memory_order_acquire); }
  /// Sends a reserve of region `slot` through the region client.
  void reserve(int slot) {
    std::vector<traffic::Ticket> tickets;
    {
      std::lock_guard lock(client_mutex_);
      tickets = client_.request(region_id(slot), clock_.now());
    }
    send(tickets);
  }
  /// The client's periodic update at the parked position: re-sends unanswered tickets.
  void retry() {
    std::vector<traffic::Ticket> tickets;
    {
      std::lock_guard lock(client_mutex_);
      tickets = client_.update(kParked, clock_.now());
    }
    send(tickets);
  }
  /// Releases every region held or asked for.
  void release_all() {
    std::vector<traffic::Ticket> tickets;
    {
      std::lock_guard lock(client_mutex_);
      tickets = client_.release_all(clock_.now());
    }
    send(tickets);
  }
  /// The server's stamp [ns, wall] of the newest grant of region `slot`, or 0.
  std::int64_t grant_stamp(int slot) const {
    return grant_stamps_[static_cast<std::size_t>(slot)].load(std::memory_order_acquire);
  }
  /// When [ns, wall] the listener last handed an input to its layer.
  std::int64_t input_ns() const override { return input_ns_.load(std::memory_order_acquire); }
  /// Source stamp [ns, wall] of the newest mask received.
  std::int64_t last_mask_stamp() const override {
    std::lock_guard lock(mutex_);
    return last_mask_stamp_;
  }

 private:
  void send(const std::vector<traffic::Ticket>& tickets) {
    for (const auto& t : tickets) {
      if (auto s = port_->send_ticket(t); !s) {
        std::cerr << "amr latency: ticket not sent: " << s.error().message << "\n";
      }
    }
  }
  /// Listener thread: the region client digests the reply (as on a robot); a changed grant
  /// state goes to the region layer at once, whose input signal wakes the costmap thread.
  /// client_mutex_ is shared with the main thread only, never with the costmap thread.
  void on_reply(const traffic::TicketReply& r) {
    if (region_ == nullptr || r.robot_id != kRxRobot) {
      return;
    }
    std::vector<traffic::Ticket> follow_up;
    costmap::GrantState grants;
    {
      std::lock_guard lock(client_mutex_);
      follow_up = client_.on_reply(r, clock_.now());
      for (int i = 0; i < kSlots; ++i) {
        if (client_.may_enter(region_id(i))) {
          grants.held_by_me.push_back(region_id(i));
        }
      }
    }
    send(follow_up);
    if (r.status == traffic::ReplyStatus::granted) {
      for (int i = 0; i < kSlots; ++i) {
        if (std::find(r.region_ids.begin(), r.region_ids.end(), region_id(i)) !=
            r.region_ids.end()) {
          grant_stamps_[static_cast<std::size_t>(i)].store(r.stamp_ns, std::memory_order_release);
        }
      }
    }
    if (grants.held_by_me == published_grants_) {
      return;  // only a change recomposes (as RobotNode does)
    }
    published_grants_ = grants.held_by_me;
    mark_input();
    grants.stamp = clock_.now();
    if (auto s = region_->set_grants(std::move(grants)); !s) {
      std::cerr << "amr latency: grant state rejected: " << s.error().message << "\n";
    }
  }

  void note_stamp(std::int64_t stamp) {
    mark_input();
    std::lock_guard lock(mutex_);
    last_mask_stamp_ = stamp;
  }
  void mark_input() { input_ns_.store(wall_ns(), std::memory_order_release); }

  core::SteadyClock clock_;
  costmap::LayeredCostmap costmap_;
  costmap::FleetLayer* fleet_ = nullptr;
  costmap::ProhibitionLayer* prohibition_ = nullptr;
  costmap::LaneLayer* lane_ = nullptr;
  costmap::RegionLayer* region_ = nullptr;
  std::mutex client_mutex_;  ///< main thread (requests) and listener (replies) only
  traffic::RegionClient client_{{kRxRobot, 0, core::from_seconds(1.0)}, {}, 1};
  std::array<std::atomic<std::int64_t>, kSlots> grant_stamps_{};
  std::vector<std::string> published_grants_;  ///< listener thread only
  std::atomic<bool> regions_in_{false};
  std::atomic<std::int64_t> input_ns_{0};
  std::unique_ptr<comm::RobotPort> port_;
  std::unique_ptr<costmap::CostmapRunner> runner_;
  std::int64_t last_pose_stamp_ = -1;  ///< listener thread only
  mutable std::mutex mutex_;
  std::int64_t last_mask_stamp_ = -1;
};

}  // namespace amr::tools::latency
