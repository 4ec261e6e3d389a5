#include "amr/traffic/region_client.hpp"

#include <algorithm>
#include <utility>

namespace amr::traffic {

std::string_view to_string(GrantState state) noexcept {
  switch (state) {
    case GrantState::outside:
      return "outside";
    case GrantState::requesting:
      return "requesting";
    case GrantState::queued:
      return "queued";
    case GrantState::granted:
      return "granted";
    case GrantState::releasing:
      return "releasing";
    case GrantState::unavailable:
      return "unavailable";
  }
  return "?";
}

RegionClient::RegionClient(RegionClientConfig config, std::vector<core::Region> regions,
                           std::uint64_t session)
    : config_(std::move(config)), session_(session) {
  set_regions(std::move(regions));
}

void RegionClient::set_regions(std::vector<core::Region> regions) {
  std::vector<Entry> next;
  for (auto& region : regions) {
    if (const Entry* old = find(region.id)) {
      Entry e = *old;
      e.region = std::move(region);
      next.push_back(std::move(e));
    } else {
      next.push_back(Entry{std::move(region)});
    }
  }
  entries_ = std::move(next);
}

RegionClient::Entry* RegionClient::find(const std::string& id) {
  for (auto& e : entries_) {
    if (e.region.id == id) {
      return &e;
    }
  }
  return nullptr;
}

const RegionClient::Entry* RegionClient::find(const std::string& id) const {
  for (const auto& e : entries_) {
    if (e.region.id == id) {
      return &e;
    }
  }
  return nullptr;
}

Ticket RegionClient::make(Entry& e, TicketAction action, core::Nanoseconds now, bool keep_state) {
  Ticket t;
  t.robot_id = config_.robot_id;
  t.region_ids = {e.region.id};
  t.action = action;
  t.session = session_;
  t.seq = next_seq_++;
  t.priority = config_.priority;
  t.server_epoch = server_epoch_;
  if (action == TicketAction::reserve) {
    const bool continuing = e.state == GrantState::requesting || e.state == GrantState::queued;
    if (!continuing || !e.asked_at) {
      e.asked_at = now;
    }
    t.waited = e.state == GrantState::granted ? core::Nanoseconds{0} : now - *e.asked_at;
  } else {
    e.asked_at.reset();
  }
  e.pending_seq = t.seq;
  e.sent_at = now;
  if (!keep_state) {
    e.state = action == TicketAction::reserve ? GrantState::requesting : GrantState::releasing;
  }
  return t;
}

std::vector<Ticket> RegionClient::update(core::Vec2 position, core::Nanoseconds now) {
  position_ = position;
  std::vector<Ticket> out;
  for (auto& e : entries_) {
    e.inside = e.region.in_inflation_region(position);
    if (e.inside) {
      e.wanted = false;
    }
    const bool on_route = std::exchange(e.on_route, false);
    if (!e.wanted || on_route || config_.off_route_release.count() <= 0) {
      e.off_route_since.reset();
    } else if (!e.off_route_since) {
      e.off_route_since = now;
    } else if (now - *e.off_route_since >= config_.off_route_release) {
      e.wanted = false;
      e.off_route_since.reset();
    }
    const bool needed = e.inside || e.wanted || on_route;
    const bool overdue = now - e.sent_at >= config_.retry_after;
    switch (e.state) {
      case GrantState::outside:
        if (e.inside) {
          out.push_back(make(e, TicketAction::reserve, now));
        }
        break;
      case GrantState::requesting:
        if (!needed) {
          out.push_back(make(e, TicketAction::release, now));
        } else if (overdue) {
          out.push_back(make(e, TicketAction::reserve, now));
        }
        break;
      case GrantState::queued:
      case GrantState::granted:
        if (!needed) {
          out.push_back(make(e, TicketAction::release, now));
        }
        break;
      case GrantState::releasing:
        if (overdue) {
          out.push_back(make(e, TicketAction::release, now));
        }
        break;
      case GrantState::unavailable:
        break;
    }
  }
  return out;
}

void RegionClient::keep_for_route(std::string_view region_id) noexcept {
  for (auto& e : entries_) {
    if (e.region.id == region_id && e.state != GrantState::outside) {
      e.on_route = true;
    }
  }
}

std::vector<Ticket> RegionClient::request(const std::string& region_id, core::Nanoseconds now) {
  std::vector<Ticket> out;
  Entry* e = find(region_id);
  if (e == nullptr || e->state != GrantState::outside) {
    return out;
  }
  e->wanted = true;
  out.push_back(make(*e, TicketAction::reserve, now));
  return out;
}

std::vector<Ticket> RegionClient::release_all(core::Nanoseconds now) {
  std::vector<Ticket> out;
  for (auto& e : entries_) {
    e.wanted = false;
    if (e.state == GrantState::requesting || e.state == GrantState::queued ||
        e.state == GrantState::granted) {
      out.push_back(make(e, TicketAction::release, now));
    }
  }
  return out;
}

std::vector<Ticket> RegionClient::on_reply(const TicketReply& reply, core::Nanoseconds now) {
  std::vector<Ticket> out;
  if (reply.server_epoch != 0) {
    server_epoch_ = reply.server_epoch;  // whoever it answers: the incarnation now serving
  }
  if (reply.robot_id != config_.robot_id) {
    return out;
  }
  const bool unsolicited = reply.seq == 0;
  if (!unsolicited && reply.session != session_) {
    return out;  // an answer to an earlier run of this robot
  }
  for (const auto& id : reply.region_ids) {
    Entry* e = find(id);
    if (e == nullptr || (!unsolicited && reply.seq != e->pending_seq)) {
      continue;  // an answer to a ticket that a newer one superseded
    }
    switch (reply.status) {
      case ReplyStatus::granted:
        e->state = GrantState::granted;
        e->place = 0;
        if (!e->inside && !e->wanted) {
          out.push_back(make(*e, TicketAction::release, now));
        }
        break;
      case ReplyStatus::queued:
        e->state = GrantState::queued;
        e->place = reply.queue_place;
        if (!e->inside && !e->wanted) {
          out.push_back(make(*e, TicketAction::release, now));
        }
        break;
      case ReplyStatus::released:
        e->state = GrantState::outside;
        e->place = 0;
        if (e->inside || e->wanted) {
          out.push_back(make(*e, TicketAction::reserve, now));
        }
        break;
      case ReplyStatus::denied:
        e->place = 0;
        if (reply.reason == ReplyReason::unknown_region ||
            reply.reason == ReplyReason::region_removed) {
          e->state = GrantState::unavailable;
        } else if (reply.reason == ReplyReason::not_holder) {
          // The server holds nothing of ours here: the release is done.
          e->state = GrantState::outside;
          if (e->inside) {
            out.push_back(make(*e, TicketAction::reserve, now));
          }
        } else {
          // duplicate / stale / stale epoch / storage error: ask again with a fresh seq (and
          // the epoch of the server that answered). A holder re-asserting its grant keeps
          // going meanwhile, as in on_server_restarted().
          const TicketAction again =
              e->state == GrantState::releasing ? TicketAction::release : TicketAction::reserve;
          out.push_back(make(*e, again, now, e->state == GrantState::granted));
        }
        break;
    }
  }
  return out;
}

std::vector<Ticket> RegionClient::on_region_state(const std::vector<RegionStatus>& states,
                                                  core::Nanoseconds now) {
  std::vector<Ticket> out;
  for (const auto& s : states) {
    Entry* e = find(s.region_id);
    // States cross replies on another topic; only act on a disagreement that outlives the
    // retry period, so a region_state older than our last ticket does not trigger one.
    if (e == nullptr || now - e->sent_at < config_.retry_after) {
      continue;
    }
    const bool server_says_mine = s.holder == config_.robot_id;
    const bool server_queues_me =
        std::find(s.queue.begin(), s.queue.end(), config_.robot_id) != s.queue.end();
    if (e->state == GrantState::granted && !server_says_mine) {
      // The server lost our grant: ask again, but keep going meanwhile (a robot inside the
      // region must not stop in it); a `queued` answer then stops it.
      out.push_back(make(*e, TicketAction::reserve, now, true));
    } else if (e->state == GrantState::queued && !server_queues_me && !server_says_mine) {
      out.push_back(make(*e, TicketAction::reserve, now));  // the server lost our request
    } else if (e->state == GrantState::queued && server_says_mine) {
      // We hold it but think we wait (a "queued" that arrived after its "granted", e.g. when
      // the replies moved to /<robot>/ticket_reply): ask again; a holder's reserve is granted.
      out.push_back(make(*e, TicketAction::reserve, now));
    } else if (e->state == GrantState::outside && server_says_mine && !e->inside) {
      out.push_back(make(*e, TicketAction::release, now));  // a grant from an earlier run
    }
  }
  return out;
}

std::vector<Ticket> RegionClient::on_server_restarted(core::Nanoseconds now) {
  std::vector<Ticket> out;
  for (auto& e : entries_) {
    if (e.state == GrantState::granted) {
      out.push_back(make(e, TicketAction::reserve, now, true));
    } else if (e.state == GrantState::queued || e.state == GrantState::requesting) {
      out.push_back(make(e, TicketAction::reserve, now));
    } else if (e.state == GrantState::releasing) {
      out.push_back(make(e, TicketAction::release, now));
    }
  }
  return out;
}

GrantState RegionClient::state(const std::string& region_id) const {
  const Entry* e = find(region_id);
  return e == nullptr ? GrantState::unavailable : e->state;
}

std::optional<std::uint32_t> RegionClient::queue_place(const std::string& region_id) const {
  const Entry* e = find(region_id);
  if (e == nullptr || e->state != GrantState::queued) {
    return std::nullopt;
  }
  return e->place;
}

std::map<std::string, GrantState> RegionClient::grant_states() const {
  std::map<std::string, GrantState> out;
  for (const auto& e : entries_) {
    out[e.region.id] = e.state;
  }
  return out;
}

}  // namespace amr::traffic
