#include "amr/traffic/region_arbiter.hpp"

#include <algorithm>
#include <set>

namespace amr::traffic {
namespace {

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

bool intersects(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  return std::any_of(a.begin(), a.end(), [&](const std::string& s) { return contains(b, s); });
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) {
    out += (out.empty() ? "" : ", ") + s;
  }
  return out;
}

}  // namespace

RegionArbiter::RegionArbiter(ArbiterConfig config, std::vector<core::Region> regions,
                             const core::Clock& clock, ArbiterJournal* journal)
    : config_(config), regions_(std::move(regions)), clock_(&clock), journal_(journal) {}

const core::Region* RegionArbiter::find_region(const std::string& id) const {
  for (const auto& r : regions_) {
    if (r.id == id) {
      return &r;
    }
  }
  return nullptr;
}

core::Result<JournalReplay> RegionArbiter::restore() {
  if (journal_ == nullptr) {
    return JournalReplay{};
  }
  auto replay = journal_->open();
  if (!replay) {
    return replay;
  }
  state_ = State{};
  pending_.clear();
  for (const auto& [robot, cursor] : replay->snapshot.cursors) {
    auto& info = state_.robots[robot];
    info.cursor = cursor;
    info.has_cursor = true;
  }
  for (const auto& [region, robot] : replay->snapshot.holders) {
    if (find_region(region) == nullptr) {
      replay->problem += (replay->problem.empty() ? "" : "; ") + std::string("region '") + region +
                         "' held by '" + robot + "' is no longer configured: dropped";
      pending_.push_back({JournalRecord::Kind::free, "", region, {}});
      continue;
    }
    state_.holders[region] = robot;
    auto& info = state_.robots[robot];
    info.alive = false;
    info.unconfirmed = true;
  }
  if (!pending_.empty()) {
    if (auto s = journal_->commit(pending_); !s) {
      return s.error();
    }
    pending_.clear();
  }
  ++version_;
  return replay;
}

TicketReply RegionArbiter::deny(const Ticket& t, ReplyReason reason, std::string detail) const {
  TicketReply r;
  r.robot_id = t.robot_id;
  r.region_ids = t.region_ids;
  r.session = t.session;
  r.seq = t.seq;
  r.status = ReplyStatus::denied;
  r.reason = reason;
  r.detail = std::move(detail);
  return r;
}

std::optional<TicketReply> RegionArbiter::validate(const Ticket& t) const {
  if (t.robot_id.empty()) {
    return deny(t, ReplyReason::invalid_ticket, "empty robot id");
  }
  if (t.region_ids.empty()) {
    return deny(t, ReplyReason::invalid_ticket, "ticket names no region");
  }
  if (epoch_ != 0 && t.server_epoch != 0 && t.server_epoch != epoch_) {
    return deny(t, ReplyReason::stale_epoch,
                "ticket was addressed to server incarnation " + std::to_string(t.server_epoch) +
                    ", this is " + std::to_string(epoch_) +
                    " (sent before a restart): not executed, ask again");
  }
  std::set<std::string> seen;
  std::vector<std::string> unknown;
  for (const auto& id : t.region_ids) {
    if (!seen.insert(id).second) {
      return deny(t, ReplyReason::invalid_ticket, "region '" + id + "' named twice");
    }
    if (find_region(id) == nullptr) {
      unknown.push_back(id);
    }
  }
  if (!unknown.empty()) {
    return deny(t, ReplyReason::unknown_region, "unknown region(s): " + join(unknown));
  }
  if (const auto it = state_.robots.find(t.robot_id);
      it != state_.robots.end() && it->second.has_cursor) {
    const TicketCursor& c = it->second.cursor;
    if (t.session < c.session || (t.session == c.session && t.seq < c.seq)) {
      return deny(t, ReplyReason::stale_seq,
                  "ticket (session " + std::to_string(t.session) + ", seq " +
                      std::to_string(t.seq) + ") is older than the last handled (session " +
                      std::to_string(c.session) + ", seq " + std::to_string(c.seq) + ")");
    }
    if (t.session == c.session && t.seq == c.seq) {
      return deny(t, ReplyReason::duplicate,
                  "ticket seq " + std::to_string(t.seq) + " was already handled");
    }
  }
  if (t.action == TicketAction::release) {
    const Waiter* waiter = nullptr;
    for (const auto& w : state_.queue) {
      if (w.robot_id == t.robot_id) {
        waiter = &w;
      }
    }
    for (const auto& id : t.region_ids) {
      const auto h = state_.holders.find(id);
      const bool holds = h != state_.holders.end() && h->second == t.robot_id;
      const bool waits = waiter != nullptr && contains(waiter->region_ids, id);
      if (!holds && !waits) {
        return deny(t, ReplyReason::not_holder,
                    "robot '" + t.robot_id + "' neither holds nor waits for region '" + id + "'");
      }
    }
  }
  return std::nullopt;
}

std::vector<TicketReply> RegionArbiter::handle(const Ticket& t) {
  if (auto denial = validate(t)) {
    return {std::move(*denial)};
  }
  State backup = state_;
  pending_.clear();
  auto& info = state_.robots[t.robot_id];
  info.cursor = {t.session, t.seq};
  info.has_cursor = true;
  info.alive = true;
  info.unconfirmed = false;
  pending_.push_back({JournalRecord::Kind::cursor, t.robot_id, "", info.cursor});

  std::vector<TicketReply> out;
  if (t.action == TicketAction::reserve) {
    reserve(t, out);
  } else {
    release(t, out);
  }
  if (!commit(std::move(backup))) {
    return {deny(t, ReplyReason::storage_error, "journal write failed; nothing changed")};
  }
  return out;
}

std::vector<TicketReply> RegionArbiter::tick() {
  std::vector<TicketReply> out;
  const bool grace_ended = grace_ && grace_over();
  if (grace_ended) {
    grace_ = false;
  }
  if ((config_.contention_window_s <= 0.0 && !grace_ended) || state_.queue.empty()) {
    return out;
  }
  State backup = state_;
  pending_.clear();
  serve_queue(out);
  if (out.empty()) {
    return out;
  }
  if (!commit(std::move(backup))) {
    grace_ = grace_ || grace_ended;  // nothing was granted: the next tick tries again
    return {};
  }
  return out;
}

bool RegionArbiter::commit(State backup) {
  if (journal_ != nullptr && !pending_.empty()) {
    if (!journal_->commit(pending_)) {
      state_ = std::move(backup);
      pending_.clear();
      return false;
    }
  }
  pending_.clear();
  ++version_;
  return true;
}

void RegionArbiter::reserve(const Ticket& t, std::vector<TicketReply>& out) {
  std::optional<core::Nanoseconds> kept_time;
  for (auto it = state_.queue.begin(); it != state_.queue.end(); ++it) {
    if (it->robot_id == t.robot_id) {
      // A re-sent request for the same regions keeps its age; any other replaces it.
      std::vector<std::string> a = it->region_ids;
      std::vector<std::string> b = t.region_ids;
      std::sort(a.begin(), a.end());
      std::sort(b.begin(), b.end());
      if (a == b) {
        kept_time = it->requested_at;
      }
      state_.queue.erase(it);
      break;
    }
  }
  Waiter w;
  w.robot_id = t.robot_id;
  w.region_ids = t.region_ids;
  w.session = t.session;
  w.seq = t.seq;
  w.priority = t.priority;
  // A request re-sent after a restart brings its age along (capped), so the queue is rebuilt
  // in its old order.
  const core::Nanoseconds waited =
      std::clamp(t.waited, core::Nanoseconds{0}, core::from_seconds(config_.max_waited_s));
  w.requested_at = kept_time.value_or(clock_->now() - waited);
  w.order = state_.next_order++;
  state_.queue.push_back(std::move(w));
  sort_queue();

  std::vector<TicketReply> effects;
  serve_queue(effects);
  // The answer to this ticket first, then what it caused for others.
  const auto mine = std::find_if(effects.begin(), effects.end(), [&](const TicketReply& r) {
    return r.robot_id == t.robot_id && r.seq == t.seq && r.session == t.session;
  });
  if (mine != effects.end()) {
    out.push_back(*mine);
    effects.erase(mine);
  }
  for (auto& r : effects) {
    out.push_back(std::move(r));
  }
}

void RegionArbiter::release(const Ticket& t, std::vector<TicketReply>& out) {
  for (const auto& id : t.region_ids) {
    const auto h = state_.holders.find(id);
    if (h != state_.holders.end() && h->second == t.robot_id) {
      free_region(id);
    }
  }
  std::erase_if(state_.queue, [&](const Waiter& w) {
    return w.robot_id == t.robot_id && intersects(w.region_ids, t.region_ids);
  });
  TicketReply r;
  r.robot_id = t.robot_id;
  r.region_ids = t.region_ids;
  r.session = t.session;
  r.seq = t.seq;
  r.status = ReplyStatus::released;
  out.push_back(std::move(r));
  serve_queue(out);
}

void RegionArbiter::free_region(const std::string& region_id) {
  state_.holders.erase(region_id);
  pending_.push_back({JournalRecord::Kind::free, "", region_id, {}});
}

void RegionArbiter::grant(const std::string& region_id, const std::string& robot_id) {
  state_.holders[region_id] = robot_id;
  pending_.push_back({JournalRecord::Kind::grant, robot_id, region_id, {}});
}

void RegionArbiter::sort_queue() {
  const double ageing = config_.ageing_per_s;
  std::stable_sort(state_.queue.begin(), state_.queue.end(),
                   [ageing](const Waiter& a, const Waiter& b) {
                     const double ka = a.priority - ageing * core::to_seconds(a.requested_at);
                     const double kb = b.priority - ageing * core::to_seconds(b.requested_at);
                     if (ka != kb) {
                       return ka > kb;
                     }
                     if (a.requested_at != b.requested_at) {
                       return a.requested_at < b.requested_at;
                     }
                     return a.order < b.order;
                   });
}

std::uint32_t RegionArbiter::place_of(std::size_t index) const {
  std::uint32_t place = 1;
  for (std::size_t j = 0; j < index; ++j) {
    if (intersects(state_.queue[j].region_ids, state_.queue[index].region_ids)) {
      ++place;
    }
  }
  return place;
}

void RegionArbiter::serve_queue(std::vector<TicketReply>& out) {
  std::set<std::string> blocked;
  // Contention window: a region is decided once its oldest waiting request is old enough;
  // then every request that came meanwhile competes by rank.
  std::map<std::string, core::Nanoseconds> oldest;
  if (config_.contention_window_s > 0.0) {
    for (const Waiter& w : state_.queue) {
      for (const auto& id : w.region_ids) {
        const auto [it, inserted] = oldest.try_emplace(id, w.requested_at);
        if (!inserted) {
          it->second = std::min(it->second, w.requested_at);
        }
      }
    }
  }
  const core::Nanoseconds now = clock_->now();
  const auto ripe_region = [&](const std::string& id) {
    const auto it = oldest.find(id);
    return it == oldest.end() ||
           core::to_seconds(now - it->second) + 1e-9 >= config_.contention_window_s;
  };
  for (std::size_t i = 0; i < state_.queue.size();) {
    const Waiter& w = state_.queue[i];
    const auto info = state_.robots.find(w.robot_id);
    if (info != state_.robots.end() && !info->second.alive) {
      ++i;  // a lost robot cannot use a grant, and does not hold others back
      continue;
    }
    // A request for regions the robot holds already is granted whatever waits before it (a
    // holder re-asserting its region after a restart must not queue behind a robot that waits
    // for that very region: neither would ever move).
    const bool holds_all =
        std::all_of(w.region_ids.begin(), w.region_ids.end(), [&](const auto& id) {
          const auto h = state_.holders.find(id);
          return h != state_.holders.end() && h->second == w.robot_id;
        });
    const bool ripe = std::all_of(w.region_ids.begin(), w.region_ids.end(), ripe_region);
    const bool can =
        holds_all ||
        (!grace_ && ripe &&
         std::all_of(w.region_ids.begin(), w.region_ids.end(), [&](const auto& id) {
           const auto h = state_.holders.find(id);
           if (h != state_.holders.end()) {
             return h->second == w.robot_id;  // its own: not held back by waiters before it
           }
           return !blocked.contains(id);
         }));
    if (!can) {
      blocked.insert(w.region_ids.begin(), w.region_ids.end());
      ++i;
      continue;
    }
    for (const auto& id : w.region_ids) {
      const auto h = state_.holders.find(id);
      if (h == state_.holders.end()) {
        grant(id, w.robot_id);
      }
    }
    TicketReply r;
    r.robot_id = w.robot_id;
    r.region_ids = w.region_ids;
    r.session = w.session;
    r.seq = w.seq;
    r.status = ReplyStatus::granted;
    out.push_back(std::move(r));
    state_.queue.erase(state_.queue.begin() + static_cast<std::ptrdiff_t>(i));
  }
  for (std::size_t i = 0; i < state_.queue.size(); ++i) {
    const std::uint32_t place = place_of(i);
    Waiter& w = state_.queue[i];
    if (place == w.reported_place) {
      continue;
    }
    w.reported_place = place;
    TicketReply r;
    r.robot_id = w.robot_id;
    r.region_ids = w.region_ids;
    r.session = w.session;
    r.seq = w.seq;
    r.status = ReplyStatus::queued;
    r.reason = grace_ ? ReplyReason::restarting : ReplyReason::none;
    r.queue_place = place;
    std::vector<std::string> holders;
    for (const auto& id : w.region_ids) {
      if (const auto h = state_.holders.find(id); h != state_.holders.end()) {
        holders.push_back(id + " held by " + h->second);
      }
    }
    r.detail = "place " + std::to_string(place) + (holders.empty() ? "" : "; " + join(holders));
    if (grace_) {
      r.detail +=
          "; server restarted: nothing is granted until every robot has reported its "
          "pose (at most " +
          std::to_string(config_.restart_grace_s).substr(0, 4) + " s)";
    } else if (holders.empty() && config_.contention_window_s > 0.0) {
      r.detail += "; free, decided by priority once the " +
                  std::to_string(config_.contention_window_s).substr(0, 4) +
                  " s contention window has passed";
    }
    out.push_back(std::move(r));
  }
}

void RegionArbiter::release_lost_outside(const std::string& robot_id,
                                         std::vector<TicketReply>& out) {
  const auto& info = state_.robots[robot_id];
  if (info.alive || !info.position) {
    return;
  }
  std::vector<std::string> freed;
  for (const auto& [region_id, holder] : state_.holders) {
    const core::Region* region = find_region(region_id);
    if (holder == robot_id && region != nullptr && !region->in_inflation_region(*info.position)) {
      freed.push_back(region_id);
    }
  }
  for (const auto& id : freed) {
    free_region(id);
  }
  if (!freed.empty()) {
    TicketReply r;
    r.robot_id = robot_id;
    r.region_ids = freed;
    r.status = ReplyStatus::released;
    r.reason = ReplyReason::lost_outside;
    r.detail = "holder lost while outside the inflation region";
    out.push_back(std::move(r));
  }
}

std::vector<TicketReply> RegionArbiter::set_robot_alive(const std::string& robot_id, bool alive) {
  auto& info = state_.robots[robot_id];
  if (info.alive == alive && !(alive && info.unconfirmed)) {
    return {};
  }
  State backup = state_;
  pending_.clear();
  info.alive = alive;
  if (alive) {
    info.unconfirmed = false;
  }
  std::vector<TicketReply> out;
  release_lost_outside(robot_id, out);
  serve_queue(out);
  if (!commit(std::move(backup))) {
    return {};  // conservative: the regions stay held
  }
  return out;
}

std::vector<TicketReply> RegionArbiter::update_robot_position(const std::string& robot_id,
                                                              core::Vec2 position) {
  auto& info = state_.robots[robot_id];
  info.position = position;
  if (grace_) {
    State backup = state_;
    pending_.clear();
    adopt_by_position(robot_id, position);
    std::erase(grace_expected_, robot_id);
    if (grace_over()) {
      grace_ = false;
    }
    std::vector<TicketReply> out;
    serve_queue(out);  // holders' own requests; everything once the grace is over
    if (!commit(std::move(backup))) {
      return {};
    }
    return out;
  }
  if (info.alive) {
    return {};
  }
  State backup = state_;
  pending_.clear();
  std::vector<TicketReply> out;
  release_lost_outside(robot_id, out);
  if (out.empty()) {
    return {};
  }
  serve_queue(out);
  if (!commit(std::move(backup))) {
    return {};
  }
  return out;
}

void RegionArbiter::begin_grace(const std::vector<std::string>& expected_robots) {
  if (config_.restart_grace_s <= 0.0) {
    return;
  }
  grace_ = true;
  grace_until_ = clock_->now() + core::from_seconds(config_.restart_grace_s);
  grace_hard_until_ = clock_->now() + core::from_seconds(2.0 * config_.restart_grace_s);
  std::set<std::string> expected(expected_robots.begin(), expected_robots.end());
  for (const auto& [region, holder] : state_.holders) {
    expected.insert(holder);
  }
  grace_expected_.assign(expected.begin(), expected.end());
  grace_named_ = !grace_expected_.empty();
  ++version_;
}

std::vector<std::string> RegionArbiter::grace_waiting_for() const {
  return grace_ ? grace_expected_ : std::vector<std::string>{};
}

bool RegionArbiter::grace_over() const {
  // Nobody named (no robot list, nothing restored): the whole grace, for robots we cannot
  // know of.
  const auto now = clock_->now();
  if (now >= grace_hard_until_) {
    return true;
  }
  // A robot that asked but whose pose has not come yet may be inside a region it held before
  // the restart (without a robot list, its pose reader is matched only after its first
  // ticket, which takes a while on a loaded host): granting now could hand that region to a
  // second robot.
  const bool unplaced_asker =
      std::any_of(state_.queue.begin(), state_.queue.end(), [&](const Waiter& w) {
        const auto r = state_.robots.find(w.robot_id);
        return r != state_.robots.end() && r->second.alive && !r->second.position;
      });
  if (unplaced_asker) {
    return false;
  }
  return now >= grace_until_ || (grace_named_ && grace_expected_.empty());
}

void RegionArbiter::adopt_by_position(const std::string& robot_id, core::Vec2 position) {
  for (const auto& region : regions_) {
    if (!region.contains(position)) {
      continue;
    }
    const auto h = state_.holders.find(region.id);
    if (h == state_.holders.end()) {
      grant(region.id, robot_id);  // it is in there: whoever asks next must wait for it
      notes_.push_back(robot_id + " is inside " + region.id + ": holds it (restart)");
    } else if (h->second != robot_id) {
      notes_.push_back(robot_id + " is inside " + region.id + ", which is held by " + h->second +
                       " (journal): the journal's holder keeps it");
    }
  }
}

core::Result<std::vector<TicketReply>> RegionArbiter::operator_release(
    const std::string& region_id) {
  if (find_region(region_id) == nullptr) {
    return core::make_error(core::ErrorCode::not_found, "unknown region '" + region_id + "'");
  }
  const auto h = state_.holders.find(region_id);
  if (h == state_.holders.end()) {
    return core::make_error(core::ErrorCode::state_error, "region '" + region_id + "' is not held");
  }
  State backup = state_;
  pending_.clear();
  TicketReply r;
  r.robot_id = h->second;
  r.region_ids = {region_id};
  r.status = ReplyStatus::released;
  r.reason = ReplyReason::operator_release;
  r.detail = "released by an operator";
  free_region(region_id);
  std::vector<TicketReply> out{std::move(r)};
  serve_queue(out);
  if (!commit(std::move(backup))) {
    return core::make_error(core::ErrorCode::io_error, "journal write failed; nothing changed");
  }
  return out;
}

std::vector<TicketReply> RegionArbiter::set_regions(std::vector<core::Region> regions) {
  State backup = state_;
  std::vector<core::Region> old = std::move(regions_);
  regions_ = std::move(regions);
  pending_.clear();
  std::vector<TicketReply> out;
  std::vector<std::pair<std::string, std::string>> removed;
  for (const auto& [region_id, holder] : state_.holders) {
    if (find_region(region_id) == nullptr) {
      removed.emplace_back(region_id, holder);
    }
  }
  for (const auto& [region_id, holder] : removed) {
    free_region(region_id);
    TicketReply r;
    r.robot_id = holder;
    r.region_ids = {region_id};
    r.status = ReplyStatus::released;
    r.reason = ReplyReason::region_removed;
    r.detail = "region removed from the configuration";
    out.push_back(std::move(r));
  }
  std::erase_if(state_.queue, [&](const Waiter& w) {
    const bool gone = std::any_of(w.region_ids.begin(), w.region_ids.end(),
                                  [&](const auto& id) { return find_region(id) == nullptr; });
    if (gone) {
      TicketReply r;
      r.robot_id = w.robot_id;
      r.region_ids = w.region_ids;
      r.session = w.session;
      r.seq = w.seq;
      r.status = ReplyStatus::denied;
      r.reason = ReplyReason::region_removed;
      r.detail = "a requested region was removed from the configuration";
      out.push_back(std::move(r));
    }
    return gone;
  });
  serve_queue(out);
  if (!commit(std::move(backup))) {
    regions_ = std::move(old);
    return {};
  }
  return out;
}

std::vector<RegionStatus> RegionArbiter::region_states() const {
  std::vector<RegionStatus> out;
  for (const auto& region : regions_) {
    RegionStatus s;
    s.region_id = region.id;
    if (const auto h = state_.holders.find(region.id); h != state_.holders.end()) {
      s.holder = h->second;
      if (const auto info = state_.robots.find(h->second); info != state_.robots.end()) {
        s.holder_lost = !info->second.alive;
        s.holder_unconfirmed = info->second.unconfirmed;
      }
    }
    for (const auto& w : state_.queue) {
      if (contains(w.region_ids, region.id)) {
        s.queue.push_back(w.robot_id);
      }
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::optional<std::string> RegionArbiter::holder_of(const std::string& region_id) const {
  if (const auto h = state_.holders.find(region_id); h != state_.holders.end()) {
    return h->second;
  }
  return std::nullopt;
}

bool RegionArbiter::is_alive(const std::string& robot_id) const {
  const auto it = state_.robots.find(robot_id);
  return it != state_.robots.end() && it->second.alive;
}

}  // namespace amr::traffic
