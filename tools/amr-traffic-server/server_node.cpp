#include "server_node.hpp"

#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include "amr/comm/wire_health.hpp"
#include "amr/traffic/ticket_identity.hpp"
#include "ticket_log.hpp"

namespace amr::tools {
namespace {

std::string join_ids(const std::vector<std::string>& ids) {
  std::string out;
  for (const auto& id : ids) {
    out += (out.empty() ? "" : ", ") + id;
  }
  return out;
}

}  // namespace

TrafficServerNode::TrafficServerNode(traffic::TrafficConfig config, traffic::MapSources sources,
                                     comm::ServerPort& port, const core::Clock& clock)
    : config_(std::move(config)),
      port_(&port),
      clock_(&clock),
      distribution_({config_.map, config_.prohibition_mask, config_.lane_mask, config_.regions},
                    std::move(sources)),
      wake_fd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
  if (wake_fd_ < 0) {
    throw std::runtime_error("amr-traffic-server: eventfd failed");
  }
}

TrafficServerNode::~TrafficServerNode() {
  ::close(wake_fd_);
}

std::int64_t TrafficServerNode::wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

core::Status TrafficServerNode::start() {
  started_at_ = clock_->now();
  const auto changes = distribution_.reload();
  if (!changes.errors.empty()) {
    std::string all;
    for (const auto& e : changes.errors) {
      all += (all.empty() ? "" : "; ") + e;
    }
    return core::make_error(core::ErrorCode::parse_error, all);
  }
  if (!config_.journal.empty()) {
    storage_ = std::make_unique<traffic::FileJournalStorage>(config_.journal);
    journal_ = std::make_unique<traffic::ArbiterJournal>(*storage_);
  }
  arbiter_ = std::make_unique<traffic::RegionArbiter>(
      config_.arbiter, distribution_.regions().value, *clock_, journal_.get());
  auto replay = arbiter_->restore();
  if (!replay) {
    return replay.error();
  }
  if (!replay->problem.empty()) {
    std::cerr << "amr-traffic-server: journal " << config_.journal.string() << ": "
              << replay->problem << "\n";
  }
  // This run's incarnation: in every reply; tickets addressed to another one (sent before a
  // restart, delivered after it) are denied, not executed twice. The wall clock at start
  // increases across restarts, as the robots' sessions do.
  epoch_ = static_cast<std::uint64_t>(std::max<std::int64_t>(wall_ns(), 1));
  arbiter_->set_epoch(epoch_);
  arbiter_->begin_grace(config_.robots);
  if (arbiter_->in_grace()) {
    std::cerr << "amr-traffic-server: restart grace: no grants for up to "
              << config_.arbiter.restart_grace_s << " s, until "
              << (arbiter_->grace_waiting_for().empty()
                      ? std::string("it has run out (no robots configured)")
                      : "every robot has reported its pose (" +
                            join_ids(arbiter_->grace_waiting_for()) + ")")
              << "\n";
  }
  comm::ServerHandlers h;
  h.on_ticket = [this](const traffic::Ticket& t) {
    post(EventKind::ticket, [this, t] { on_ticket(t); });
  };
  h.on_pose = [this](const comm::RobotPoseSample& p) {
    post(EventKind::pose, [this, p] {
      const auto* before = relay_.find(p.robot_id);
      const std::optional<core::Vec2> was = before != nullptr && before->has_pose
                                                ? std::optional(before->pose.position())
                                                : std::nullopt;
      relay_.on_pose({p.robot_id, p.pose, p.twist, p.radius_m, p.stamp_ns, true, true});
      relay_new_pose(p.robot_id, was);
      const bool grace = arbiter_->in_grace();
      send(arbiter_->update_robot_position(p.robot_id, p.pose.position()));
      log_grace(grace);
      if (!arbiter_->is_alive(p.robot_id)) {
        send(arbiter_->set_robot_alive(p.robot_id, true));
      }
      publish_region_state_if_changed();
    });
  };
  h.on_robot_liveliness = [this](const std::string& id, bool alive) {
    post(EventKind::other, [this, id, alive] {
      const auto* before = relay_.find(id);
      if (before == nullptr || before->alive != alive) {
        std::cerr << "amr-traffic-server: " << id
                  << (alive ? ": pose writer alive\n"
                            : ": pose writer lost (liveliness lapsed, or the writer is gone): "
                              "LOST\n");
      }
      relay_.on_liveliness(id, alive);
      send(arbiter_->set_robot_alive(id, alive));
      publish_region_state_if_changed();
    });
  };
  h.on_rejected = [this](const comm::Rejection& r) {
    post(EventKind::other, [this, r] { on_rejected(r); });
  };
  h.on_identity = [this](const comm::RemoteIdentity& r) {
    post(EventKind::other, [this, r] { on_identity(r); });
  };
  if (auto s = port_->start(std::move(h)); !s) {
    return s;
  }
  for (const auto& id : config_.robots) {
    watch(id);
  }
  for (const auto& s : arbiter_->region_states()) {
    if (!s.holder.empty()) {
      watch(s.holder);  // restored holders: hear their liveliness
    }
  }
  publish_changes(changes);
  // Always, also when nothing was restored (version 0): a late joiner's transient-local
  // reader gets the state without waiting for the first ticket.
  publish_region_state();
  return {};
}

void TrafficServerNode::post(EventKind kind, std::function<void()> event) {
  const bool first = tickets_first_ && kind == EventKind::ticket;
  {
    std::lock_guard lock(events_mutex_);
    const std::uint64_t seq = next_event_seq_++;
    (first ? urgent_ : events_).push_back({std::move(event), seq});
    if (tickets_first_ && kind == EventKind::other) {
      barriers_.push_back(seq);
    }
  }
  if (first) {
    urgent_waiting_.store(true, std::memory_order_release);
  }
  // Wakes the event thread; a non-blocking eventfd write never waits (the counter saturates
  // only after 2^64 - 2 unread signals).
  const std::uint64_t one = 1;
  (void)!::write(wake_fd_, &one, sizeof one);
}

std::function<void()> TrafficServerNode::next_event(bool tickets_only) {
  std::lock_guard lock(events_mutex_);
  // A ticket overtakes poses only: never a liveliness change (or other event) that came first.
  const bool ticket_may_go =
      !urgent_.empty() && (barriers_.empty() || urgent_.front().seq < barriers_.front());
  std::deque<QueuedEvent>* from = nullptr;
  if (ticket_may_go) {
    from = &urgent_;
  } else if (!tickets_only && !events_.empty()) {
    from = &events_;
    if (!barriers_.empty() && events_.front().seq == barriers_.front()) {
      barriers_.pop_front();
    }
  }
  if (from == nullptr) {
    urgent_waiting_.store(false, std::memory_order_relaxed);
    return {};
  }
  std::function<void()> e = std::move(from->front().run);
  from->pop_front();
  urgent_waiting_.store(!urgent_.empty(), std::memory_order_relaxed);
  return e;
}

std::size_t TrafficServerNode::process_events() {
  // Drain the wake-up first: an event posted from here on signals again.
  std::uint64_t signals = 0;
  (void)!::read(wake_fd_, &signals, sizeof signals);
  std::size_t n = 0;
  while (auto e = next_event(false)) {
    e();
    ++n;
    // A queue that never runs dry (a burst of poses) still lets the deltas out.
    if (!near_moved_.empty() && clock_->now() - near_pending_since_ >= kNearFlushAfter) {
      flush_near_moved(clock_->now());
    }
  }
  if (!near_moved_.empty()) {
    flush_near_moved(clock_->now());
  }
  return n;
}

void TrafficServerNode::serve_urgent() {
  if (!urgent_waiting_.load(std::memory_order_acquire)) {
    return;  // the common case: one atomic load between two writes
  }
  while (auto e = next_event(true)) {
    e();
  }
}

void TrafficServerNode::watch(const std::string& robot_id) {
  if (watched_.insert(robot_id).second) {
    if (auto s = port_->watch_robot(robot_id); !s) {
      std::cerr << "amr-traffic-server: cannot watch " << robot_id << ": " << s.error().message
                << "\n";
    }
  }
}

namespace {

/// A participant not yet named by discovery (authentication comes first): its GUID prefix.
std::string guid_label(const comm::ParticipantKey& key) {
  std::ostringstream hex;
  hex << "guid:" << std::hex;
  for (const auto b : key) {
    hex << (b < 16 ? "0" : "") << static_cast<int>(b);
  }
  return hex.str();
}

}  // namespace

void TrafficServerNode::on_identity(const comm::RemoteIdentity& r) {
  const std::string name = r.name.empty() ? guid_label(r.key) : r.name;
  if (!r.name.empty()) {
    identities_.erase(guid_label(r.key));  // named now: drop the GUID placeholder
  }
  const auto it = identities_.find(name);
  if (it != identities_.end() && !r.authenticated && r.detail.empty() &&
      !it->second.authenticated && !it->second.detail.empty() && it->second.subject == r.subject) {
    return;  // a re-announcement of a participant already rejected
  }
  const bool changed = it == identities_.end() || it->second.authenticated != r.authenticated ||
                       it->second.subject != r.subject || it->second.detail != r.detail;
  if (changed && r.authenticated) {
    std::cerr << "amr-traffic-server: authenticated participant " << name << " as " << r.subject
              << "\n";
  } else if (changed && !r.detail.empty()) {
    std::cerr << "amr-traffic-server: rejected participant " << name
              << (r.subject.empty() ? "" : " (claims " + r.subject + ")") << ": " << r.detail
              << "\n";
  }
  identities_[name] = r;
  if (r.authenticated || !r.detail.empty()) {
    pending_since_.erase(name);
  } else {
    pending_since_.emplace(name, clock_->now());
  }
}

void TrafficServerNode::expire_pending_identities() {
  // A local handshake takes well under a second; one still open after this never completes.
  constexpr auto kHandshakeLimit = core::from_seconds(3.0);
  const auto now = clock_->now();
  for (auto it = pending_since_.begin(); it != pending_since_.end();) {
    auto id = identities_.find(it->first);
    if (id == identities_.end() || now - it->second < kHandshakeLimit) {
      ++it;
      continue;
    }
    comm::RemoteIdentity r = id->second;
    r.detail = "not authenticated within 3 s: certificate issued by \"" +
               (r.issuer.empty() ? std::string("?") : r.issuer) +
               "\", not by the site identity CA, or expired, or revoked";
    it = pending_since_.erase(it);
    on_identity(r);
  }
}

void TrafficServerNode::on_ticket(const traffic::Ticket& t) {
  watch(t.robot_id);
  const auto replies = arbiter_->handle(t);
  if (log_tickets_) {
    std::cerr << "amr-traffic-server: "
              << ticket_log_line(core::to_seconds(clock_->now() - started_at_), t, replies) << "\n";
  }
  for (const auto& r : replies) {
    if (r.status == traffic::ReplyStatus::denied) {
      std::cerr << "amr-traffic-server: denied " << traffic::to_string(t.action) << " of "
                << t.robot_id << " seq " << t.seq << ": " << r.detail << "\n";
    }
  }
  send(replies);
  publish_region_state_if_changed();
}

void TrafficServerNode::send(const std::vector<traffic::TicketReply>& replies) {
  for (auto r : replies) {
    r.stamp_ns = wall_ns();  // the write() time the robot's grant latency is measured from
    r.server_epoch = epoch_;
    if (config_.ticket_reply_per_robot && port_->publish_own_ticket_reply(r).ok()) {
      continue;
    }
    if (auto s = port_->publish_ticket_reply(r); !s) {
      std::cerr << "amr-traffic-server: reply to " << r.robot_id << ": " << s.error().message
                << "\n";
    }
  }
}

void TrafficServerNode::publish_region_state_if_changed() {
  if (arbiter_->version() == published_state_version_) {
    return;
  }
  if (config_.region_state_max_rate_hz > 0.0 && clock_->now() < next_state_) {
    return;  // tick() publishes the newest state when the cap allows
  }
  publish_region_state();
}

void TrafficServerNode::publish_region_state() {
  published_state_version_ = arbiter_->version();
  if (config_.region_state_max_rate_hz > 0.0) {
    next_state_ = clock_->now() + core::from_seconds(1.0 / config_.region_state_max_rate_hz);
  }
  if (auto s = port_->publish_region_state(arbiter_->region_states(), wall_ns()); !s) {
    std::cerr << "amr-traffic-server: publishing region_state: " << s.error().message << "\n";
  }
}

void TrafficServerNode::log_grace(bool was_in_grace) {
  for (const auto& note : arbiter_->take_notes()) {
    std::cerr << "amr-traffic-server: " << note << "\n";
  }
  if (was_in_grace && !arbiter_->in_grace()) {
    std::cerr << "amr-traffic-server: restart grace over after "
              << core::to_seconds(clock_->now() - started_at_) << " s: granting\n";
  }
}

void TrafficServerNode::on_rejected(const comm::Rejection& r) {
  // A broken or hostile writer can send thousands a second: count all, log the first few of
  // each topic and then one line per 100.
  const std::uint64_t n = ++rejected_[comm::ros_name(r.topic)];
  if (n <= 3 || n % 100 == 0) {
    std::cerr << "amr-traffic-server: rejected a sample on " << comm::ros_name(r.topic) << ": "
              << r.reason << " (" << n << " so far)\n";
  }
}

void TrafficServerNode::publish_changes(const traffic::MapDistribution::Changes& c) {
  const auto stamp = wall_ns();
  auto report = [](const char* what, const core::Status& s) {
    if (!s) {
      std::cerr << "amr-traffic-server: publishing " << what << ": " << s.error().message << "\n";
    }
  };
  if (c.map) {
    report("map",
           port_->publish_map({distribution_.map().value, distribution_.map().version, stamp}));
  }
  if (c.prohibition_mask) {
    const auto& p = distribution_.prohibition_mask();
    report("prohibition_mask", port_->publish_prohibition_mask({p.value, p.version, stamp}));
  }
  if (c.lane_mask) {
    const auto& p = distribution_.lane_mask();
    report("lane_mask", port_->publish_lane_mask({p.value, p.version, stamp}));
  }
  if (c.regions) {
    const auto& p = distribution_.regions();
    report("regions", port_->publish_regions({p.value, p.version, stamp}));
  }
}

void TrafficServerNode::tick() {
  expire_pending_identities();
  const auto now = clock_->now();
  const bool grace = arbiter_->in_grace();
  const auto ripe = arbiter_->tick();
  log_grace(grace);
  if (!ripe.empty()) {
    if (log_tickets_) {
      std::cerr << "amr-traffic-server: "
                << event_log_line(core::to_seconds(now - started_at_), "tick", ripe) << "\n";
    }
    send(ripe);
    publish_region_state_if_changed();
  }
  if (config_.region_state_max_rate_hz > 0.0) {
    publish_region_state_if_changed();  // a change held back by the cap
  }
  if (now >= next_relay_) {
    publish_fleet(now, true);
  } else if (relay_pending_ && now >= next_capped_relay_) {
    publish_fleet(now, false);
  }
}

void TrafficServerNode::relay_new_pose(const std::string& robot_id, std::optional<core::Vec2> was) {
  if (!config_.relay_on_pose) {
    return;
  }
  const auto now = clock_->now();
  if (config_.relay_radius_m > 0.0) {
    // The robots near where it is or was hear of it (one it moved away from learns it left),
    // and it hears of the robots it came near (a first pose included): a robot that does not
    // move is relayed on its own poses only.
    const auto* moved = relay_.find(robot_id);
    if (moved == nullptr) {
      return;
    }
    const core::Vec2 at = moved->pose.position();
    const double r = config_.relay_radius_m;
    const bool mover_watched = watched_.contains(robot_id);
    const auto mark = [&](const std::string& target, const std::string& about) {
      if (near_moved_.empty()) {
        near_pending_since_ = now;
      }
      near_moved_[target].insert(about);
    };
    for (const auto& [id, t] : relay_.tracks()) {
      if (!t.has_pose || id == robot_id) {
        continue;
      }
      const core::Vec2 there = t.pose.position();
      const bool near_now = core::distance(there, at) <= r;
      const bool near_before = was && core::distance(there, *was) <= r;
      if ((near_now || near_before) && watched_.contains(id)) {
        mark(id, robot_id);
      }
      if (near_now && !near_before && mover_watched) {
        mark(robot_id, id);
      }
    }
    return;  // process_events() sends the deltas once the queue is drained
  }
  if (now >= next_capped_relay_) {
    publish_fleet(now, false);
  } else {
    relay_pending_ = true;  // tick() publishes it when the cap allows
  }
}

void TrafficServerNode::flush_near_moved(core::Nanoseconds now) {
  if (now < next_capped_relay_) {
    relay_pending_ = true;  // tick() sends them when the cap allows
    return;
  }
  relay_pending_ = false;
  if (config_.relay_max_rate_hz > 0.0) {
    next_capped_relay_ = now + core::from_seconds(1.0 / config_.relay_max_rate_hz);
  }
  const std::int64_t stamp = wall_ns();
  std::vector<comm::FleetEntry> delta;
  // Taken out first: the tickets served between the writes must not meet a changing map.
  const auto targets = std::exchange(near_moved_, {});
  for (const auto& [target, moved] : targets) {
    delta.clear();
    for (const auto& id : moved) {
      if (const auto* t = relay_.find(id)) {
        delta.push_back({{t->robot_id, t->pose, t->twist, t->radius_m, t->stamp_ns}, t->alive});
      }
    }
    (void)port_->publish_robot_fleet(target, delta, stamp);
    serve_urgent();  // a ticket does not wait for the rest of the deltas
  }
}

void TrafficServerNode::publish_fleet(core::Nanoseconds now, bool heartbeat) {
  if (config_.relay_radius_m > 0.0 && !heartbeat) {
    flush_near_moved(now);  // between heartbeats near robots get what moved
    return;
  }
  relay_pending_ = false;
  std::vector<comm::FleetEntry> fleet;
  for (const auto& t : relay_.fleet()) {
    fleet.push_back({{t.robot_id, t.pose, t.twist, t.radius_m, t.stamp_ns}, t.alive});
  }
  if (fleet.empty()) {
    next_relay_ = now + core::from_seconds(1.0 / config_.relay_rate_hz);
    return;  // nothing sent: the cap's slot stays free
  }
  if (config_.relay_max_rate_hz > 0.0) {
    next_capped_relay_ = now + core::from_seconds(1.0 / config_.relay_max_rate_hz);
  }
  const std::int64_t stamp = wall_ns();
  if (config_.relay_radius_m <= 0.0) {
    next_relay_ = now + core::from_seconds(1.0 / config_.relay_rate_hz);
    (void)port_->publish_multi_robot(fleet, stamp);
    return;
  }
  // The heartbeat: the whole fleet, and every watched robot its whole near list. The deltas
  // still queued are in one or the other (a robot that moved away is in /multi_robot only).
  next_relay_ = now + core::from_seconds(1.0 / config_.relay_rate_hz);
  (void)port_->publish_multi_robot(fleet, stamp);
  near_moved_.clear();
  std::vector<comm::FleetEntry> near;
  for (const auto& target : fleet) {
    const std::string& id = target.pose.robot_id;
    if (!watched_.contains(id)) {
      continue;
    }
    near.clear();
    for (const auto& e : fleet) {
      if (core::distance(e.pose.pose.position(), target.pose.pose.position()) <=
          config_.relay_radius_m) {
        near.push_back(e);
      }
    }
    (void)port_->publish_robot_fleet(id, near, stamp);
    serve_urgent();  // nor for the rest of the heartbeat
  }
}

std::chrono::milliseconds TrafficServerNode::idle_timeout(std::chrono::milliseconds limit) const {
  const auto now = clock_->now();
  core::Nanoseconds due = next_relay_;
  if (relay_pending_) {
    due = std::min(due, next_capped_relay_);
  }
  if (arbiter_ && arbiter_->version() != published_state_version_) {
    due = std::min(due, next_state_);
  }
  const auto left =
      std::chrono::ceil<std::chrono::milliseconds>(std::max(due - now, core::Nanoseconds{0}));
  return std::min(limit, left);
}

std::string TrafficServerNode::reload() {
  const auto changes = distribution_.reload();
  std::ostringstream out;
  if (changes.regions) {
    send(arbiter_->set_regions(distribution_.regions().value));
    publish_region_state_if_changed();
  }
  publish_changes(changes);
  out << (changes.errors.empty() ? "ok" : "error") << " reload:";
  out << (changes.map ? " map" : "") << (changes.prohibition_mask ? " prohibition_mask" : "")
      << (changes.lane_mask ? " lane_mask" : "") << (changes.regions ? " regions" : "")
      << (changes.any() ? " republished" : " nothing changed") << "\n";
  for (const auto& e : changes.errors) {
    out << "  rejected: " << e << "\n";
  }
  return out.str();
}

std::string TrafficServerNode::status() const {
  std::ostringstream out;
  out << "ok\nrobots:\n";
  for (const auto& t : relay_.fleet()) {
    out << "  " << t.robot_id << "  x=" << t.pose.x << " y=" << t.pose.y << " yaw=" << t.pose.yaw
        << "  " << (t.alive ? "alive" : "LOST") << "\n";
  }
  out << "regions:\n";
  for (const auto& s : arbiter_->region_states()) {
    out << "  " << s.region_id << "  holder=" << (s.holder.empty() ? "-" : s.holder)
        << (s.holder_lost ? " (held by lost robot)" : "")
        << (s.holder_unconfirmed ? " (restored, unconfirmed)" : "") << "  queue=[";
    for (std::size_t i = 0; i < s.queue.size(); ++i) {
      out << (i ? " " : "") << s.queue[i];
    }
    out << "]\n";
  }
  out << "server: epoch=" << epoch_;
  if (arbiter_->in_grace()) {
    out << "  restart grace (waiting for: " << join_ids(arbiter_->grace_waiting_for()) << ")";
  }
  out << "\n";
  // Per topic and reader: samples that did not decode (malformed payloads) and samples that
  // decoded but failed the checks (rejected), both dropped.
  out << "wire:\n" << comm::format_wire_health(comm::wire_health());
  for (const auto& [topic, n] : rejected_) {
    out << "  " << topic << "  rejected=" << n << "\n";
  }
  if (!identities_.empty()) {
    out << "identities:\n";
    for (const auto& [name, r] : identities_) {
      out << "  " << name << "  ";
      if (r.authenticated && !r.subject.empty()) {
        const auto cn = traffic::common_name(r.subject);
        out << "authenticated subject=\"" << r.subject << "\""
            << (cn.empty() ? "" : " robot=" + cn);
      } else if (r.detail.empty()) {
        out << "authenticating" << (r.subject.empty() ? "" : " subject=\"" + r.subject + "\"");
      } else {
        out << "REJECTED: " << r.detail;
      }
      out << "\n";
    }
  }
  out << "masks:\n"
      << "  map v" << distribution_.map().version << "\n"
      << "  prohibition_mask v" << distribution_.prohibition_mask().version << "\n"
      << "  lane_mask v" << distribution_.lane_mask().version << "\n"
      << "  regions v" << distribution_.regions().version << "\n";
  return out.str();
}

std::string TrafficServerNode::control(const std::string& request) {
  std::istringstream in(request);
  std::string verb, arg;
  in >> verb >> arg;
  if (verb == "status") {
    return status();
  }
  if (verb == "reload") {
    return reload();
  }
  if (verb == "release-lost" && !arg.empty()) {
    // The dashboard's release: only while `holder` still holds it and is lost, checked here
    // on the arbiter's thread (the dashboard's view may be a moment old: the robot may be
    // back, or the region already granted to the next robot).
    std::string holder;
    in >> holder;
    const auto states = arbiter_->region_states();
    const auto it = std::find_if(states.begin(), states.end(), [&](const traffic::RegionStatus& s) {
      return s.region_id == arg;
    });
    if (it != states.end() && (it->holder != holder || !it->holder_lost)) {
      return "error region '" + arg + "' is held by " +
             (it->holder.empty() ? std::string("nobody") : it->holder) +
             (it->holder_lost ? " (lost)" : "") + " now, not by lost " + holder +
             ": not released\n";
    }
    verb = "release";
  }
  if (verb == "release" && !arg.empty()) {
    auto replies = arbiter_->operator_release(arg);
    if (!replies) {
      return "error " + replies.error().message + "\n";
    }
    if (log_tickets_) {
      std::cerr << "amr-traffic-server: "
                << event_log_line(core::to_seconds(clock_->now() - started_at_),
                                  "operator release " + arg, *replies)
                << "\n";
    }
    send(*replies);
    publish_region_state_if_changed();
    return "ok released " + arg + "\n";
  }
  return "error unknown request \"" + request +
         "\" (status | release REGION | release-lost REGION HOLDER | reload)\n";
}

}  // namespace amr::tools
