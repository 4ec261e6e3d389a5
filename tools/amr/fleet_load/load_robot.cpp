#include "load_robot.hpp"

#include <time.h>

#include <algorithm>
#include <cmath>

#include "amr/comm/converters.hpp"
#include "amr/comm/dds_ports.hpp"
#include "amr/msg/amr_msgsPubSubTypes.h"

namespace amr::tools::fleet_load {

namespace {

/// Reservoir size per robot and figure: enough for a p99 of the fleet, bounded memory at 100
/// robots (a robot reads up to ~100 000 relayed poses a second there).
constexpr std::size_t kKeep = 20'000;

template <class PubSub, class Msg>
std::uint64_t cdr_bytes(Msg& m) {
  PubSub type;
  return type.getSerializedSizeProvider(&m)();
}

}  // namespace

std::int64_t realtime_ns() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

LoadRobot::LoadRobot(std::string id, int index, std::vector<std::string> regions,
                     std::uint64_t session, std::uint64_t salt, double near_m)
    : id_(std::move(id)),
      index_(index),
      regions_(std::move(regions)),
      session_(session),
      near_m_(near_m),
      rng_(static_cast<std::minstd_rand::result_type>(salt % 2147483646U + 1U)) {}

LoadRobot::~LoadRobot() {
  port_.reset();
}

core::Result<std::unique_ptr<LoadRobot>> LoadRobot::create(const config::CommConfig& comm,
                                                           std::string id, int index,
                                                           std::vector<std::string> regions,
                                                           std::uint64_t session, double near_m) {
  auto port = comm::make_dds_robot_port(comm, id);
  if (!port) {
    return core::make_error(port.error().code, id + ": " + port.error().message);
  }
  std::unique_ptr<LoadRobot> robot(new LoadRobot(std::move(id), index, std::move(regions), session,
                                                 static_cast<std::uint64_t>(index), near_m));
  if (auto s = robot->start(std::move(*port)); !s) {
    return s.error();
  }
  return robot;
}

core::Status LoadRobot::start(std::unique_ptr<comm::RobotPort> port) {
  port_ = std::move(port);
  comm::RobotHandlers h;
  h.on_multi_robot = [this](const std::vector<comm::FleetEntry>& f) { on_multi_robot(f); };
  h.on_ticket_reply = [this](const traffic::TicketReply& r) { on_reply(r); };
  h.on_region_state = [this](const std::vector<traffic::RegionStatus>& s) { on_region_state(s); };
  h.on_server_presence = [this](bool present) {
    const std::lock_guard lock(mutex_);
    server_seen_ = present;
  };
  return port_->start(std::move(h));
}

bool LoadRobot::sees_whole_fleet(std::size_t fleet_size) const {
  const std::lock_guard lock(mutex_);
  return server_seen_ && alive_in_fleet_ >= fleet_size;
}

std::size_t LoadRobot::alive_seen() const {
  const std::lock_guard lock(mutex_);
  return alive_in_fleet_;
}

core::Status LoadRobot::publish_pose(double t_s) {
  // Homes on a 2 m grid, ten to a row; each drives a 0.5 m circle at 0.3 m/s, so every pose
  // is new (the relay forwards changes).
  const double hx = 1.0 + 2.0 * (index_ % 10);
  const double hy = 1.0 + 2.0 * (index_ / 10);
  const double w = 0.3 / 0.5;
  comm::RobotPoseSample p;
  p.robot_id = id_;
  p.pose = {hx + 0.5 * std::cos(w * t_s), hy + 0.5 * std::sin(w * t_s), w * t_s + M_PI / 2};
  p.twist = {0.3, w};
  p.radius_m = 0.3;
  p.stamp_ns = realtime_ns();
  {
    const std::lock_guard lock(mutex_);
    own_x_ = p.pose.x;
    own_y_ = p.pose.y;
  }
  return port_->publish_pose(p);
}

core::Status LoadRobot::send(traffic::TicketAction action, const std::string& region) {
  traffic::Ticket t;
  t.robot_id = id_;
  t.region_ids = {region};
  t.action = action;
  t.session = session_;
  t.seq = ++seq_;
  {
    const std::lock_guard lock(mutex_);
    t.server_epoch = server_epoch_;
    outstanding_[t.seq] = realtime_ns();
    if (measuring_) {
      ++figures_.tickets_sent;
    }
  }
  return port_->send_ticket(t);
}

core::Status LoadRobot::tick_tickets(double t_s, double tickets_per_s, double hold_s) {
  if (!held_.empty() && t_s >= release_at_s_) {
    const std::string region = std::exchange(held_, {});
    return send(traffic::TicketAction::release, region);
  }
  if (tickets_per_s <= 0.0 || regions_.empty() || !held_.empty()) {
    return {};
  }
  if (next_ticket_s_ == 0.0) {
    // Spread the fleet's first tickets over one period instead of sending them together.
    next_ticket_s_ = t_s + std::uniform_real_distribution<double>(0.0, 1.0 / tickets_per_s)(rng_);
  }
  if (t_s < next_ticket_s_) {
    return {};
  }
  next_ticket_s_ += 1.0 / tickets_per_s;
  held_ = regions_[next_region_++ % regions_.size()];
  release_at_s_ = t_s + hold_s;
  return send(traffic::TicketAction::reserve, held_);
}

void LoadRobot::keep_sample(std::vector<double>& samples, double value) {
  // Reservoir sampling (algorithm R): every sample equally likely to be kept.
  ++relay_seen_;
  if (samples.size() < kKeep) {
    samples.push_back(value);
    return;
  }
  const auto j = std::uniform_int_distribution<std::uint64_t>(0, relay_seen_ - 1)(rng_);
  if (j < kKeep) {
    samples[j] = value;
  }
}

void LoadRobot::on_multi_robot(const std::vector<comm::FleetEntry>& fleet) {
  const std::int64_t now = realtime_ns();
  std::size_t id_chars = 0;
  std::size_t alive = 0;
  for (const auto& e : fleet) {
    id_chars += e.pose.robot_id.size();
    alive += e.alive ? 1 : 0;
  }
  const std::lock_guard lock(mutex_);
  // The most seen in one list: with relay_radius_m the near lists are shorter than the
  // heartbeat's whole fleet.
  alive_in_fleet_ = std::max(alive_in_fleet_, alive);
  for (const auto& e : fleet) {
    if (e.pose.robot_id == id_) {
      continue;
    }
    std::int64_t& newest = newest_stamp_[e.pose.robot_id];
    if (e.pose.stamp_ns > newest) {
      newest = e.pose.stamp_ns;
      const bool near = near_m_ <= 0.0 ||
                        std::hypot(e.pose.pose.x - own_x_, e.pose.pose.y - own_y_) <= near_m_ - 0.5;
      if (measuring_ && near) {
        keep_sample(figures_.relay_ms, static_cast<double>(now - e.pose.stamp_ns) / 1e6);
      }
    }
  }
  if (!measuring_) {
    return;
  }
  ++figures_.fleet_lists;
  // The payload's CDR size depends only on the entry count and the id lengths: computed once
  // per shape by the generated type's size provider.
  const std::size_t key = fleet.size() * 1'000'003U + id_chars;
  auto it = fleet_bytes_.find(key);
  if (it == fleet_bytes_.end()) {
    auto m = comm::to_msg(fleet, now);
    it = fleet_bytes_.emplace(key, m ? cdr_bytes<msg::MultiRobotPubSubType>(*m) : 0).first;
  }
  figures_.bytes_received += it->second;
  figures_.fleet_bytes += it->second;
}

void LoadRobot::on_reply(const traffic::TicketReply& reply) {
  const std::int64_t now = realtime_ns();
  const std::lock_guard lock(mutex_);
  if (reply.server_epoch != 0) {
    server_epoch_ = reply.server_epoch;
  }
  if (measuring_) {
    // Each reply it reads costs bandwidth: every reply on /ticket_reply, or only its own
    // (/<robot>/ticket_reply, ticket_reply_per_robot).
    if (auto m = comm::to_msg(reply)) {
      const std::uint64_t n = cdr_bytes<msg::TicketReplyPubSubType>(*m);
      figures_.bytes_received += n;
      figures_.reply_bytes += n;
    }
  }
  if (reply.robot_id != id_ || reply.session != session_) {
    return;
  }
  const auto it = outstanding_.find(reply.seq);
  if (it == outstanding_.end()) {
    return;  // a later reply to the same ticket (queued, then granted)
  }
  if (measuring_) {
    figures_.ticket_rtt_ms.push_back(static_cast<double>(now - it->second) / 1e6);
    if (reply.stamp_ns > 0) {
      // Both stamps are CLOCK_REALTIME of this machine: the way out (the request's delivery
      // and the server's event queue) apart from the way back.
      figures_.ticket_out_ms.push_back(static_cast<double>(reply.stamp_ns - it->second) / 1e6);
    }
  }
  outstanding_.erase(it);
}

void LoadRobot::on_region_state(const std::vector<traffic::RegionStatus>& states) {
  const std::lock_guard lock(mutex_);
  if (!measuring_) {
    return;
  }
  if (auto m = comm::to_msg(states, realtime_ns())) {
    const std::uint64_t n = cdr_bytes<msg::RegionStateListPubSubType>(*m);
    figures_.bytes_received += n;
    figures_.state_bytes += n;
  }
}

void LoadRobot::start_measuring() {
  const std::lock_guard lock(mutex_);
  measuring_ = true;
  outstanding_.clear();
}

RobotFigures LoadRobot::finish(std::int64_t now_ns, std::int64_t stale_after_ns) {
  const std::lock_guard lock(mutex_);
  measuring_ = false;
  RobotFigures f = std::move(figures_);
  f.tickets_unanswered = outstanding_.size();
  for (const auto& [other, stamp] : newest_stamp_) {
    f.stale_robots += now_ns - stamp > stale_after_ns ? 1 : 0;
  }
  return f;
}

}  // namespace amr::tools::fleet_load
