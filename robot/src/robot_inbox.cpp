#include "amr/robot/robot_inbox.hpp"

#include <utility>

#include "amr/robot/known_fleet.hpp"

namespace amr::robot {

comm::RobotHandlers RobotInbox::handlers() {
  comm::RobotHandlers h;
  h.on_map = [this](const comm::Grid8Sample& m) {
    const std::lock_guard lock(mutex_);
    pending_.map = m;
    latest_map_ = m;
  };
  h.on_prohibition_mask = [this](const comm::Grid8Sample& m) {
    const std::lock_guard route(route_mutex_[route_prohibition]);
    const bool fed = feed_ != nullptr && feed_->on_prohibition_mask(m);
    const std::lock_guard lock(mutex_);
    pending_.prohibition_mask = m;
    pending_.prohibition_mask_fed = fed;
  };
  h.on_lane_mask = [this](const comm::Grid16Sample& m) {
    const std::lock_guard route(route_mutex_[route_lane]);
    const bool fed = feed_ != nullptr && feed_->on_lane_mask(m);
    const std::lock_guard lock(mutex_);
    pending_.lane_mask = m;
    pending_.lane_mask_fed = fed;
  };
  h.on_regions = [this](const comm::RegionsSample& r) {
    const std::lock_guard lock(mutex_);
    pending_.regions = r;
  };
  h.on_multi_robot = [this](const std::vector<comm::FleetEntry>& fleet) {
    const std::lock_guard route(route_mutex_[route_fleet]);
    if (feed_ != nullptr) {
      feed_->on_multi_robot(fleet);
      return;
    }
    const std::lock_guard lock(mutex_);
    if (!pending_.fleet) {
      pending_.fleet.emplace();
    }
    merge_fleet(*pending_.fleet, fleet);  // deltas between drains add up, sorted by id
  };
  h.on_ticket_reply = [this](const traffic::TicketReply& reply) {
    const std::lock_guard route(route_mutex_[route_reply]);
    if (feed_ != nullptr) {
      feed_->on_ticket_reply(reply);
      return;
    }
    const std::lock_guard lock(mutex_);
    pending_.replies.push_back(reply);
  };
  h.on_region_state = [this](const std::vector<traffic::RegionStatus>& states) {
    const std::lock_guard lock(mutex_);
    pending_.region_state = states;
  };
  h.on_server_presence = [this](bool present) {
    const std::lock_guard lock(mutex_);
    pending_.server_presence.push_back(present);
  };
  h.on_rejected = [this](const comm::Rejection& r) {
    const std::lock_guard lock(mutex_);
    pending_.rejections.push_back(r);
  };
  return h;
}

InboxBatch RobotInbox::drain() {
  const std::lock_guard lock(mutex_);
  return std::exchange(pending_, InboxBatch{});
}

std::optional<comm::Grid8Sample> RobotInbox::latest_map() const {
  const std::lock_guard lock(mutex_);
  return latest_map_;
}

void RobotInbox::attach(InboxFeed* feed) {
  // Every routed handler waits here, so nothing routed is queued or fed meanwhile; only
  // drain() (which takes mutex_ alone) may run.
  const std::scoped_lock routes(route_mutex_[route_fleet], route_mutex_[route_reply],
                                route_mutex_[route_prohibition], route_mutex_[route_lane]);
  feed_ = feed;
  if (feed == nullptr) {
    return;
  }
  std::optional<std::vector<comm::FleetEntry>> fleet;
  std::vector<traffic::TicketReply> replies;
  std::optional<comm::Grid8Sample> prohibition;
  std::optional<comm::Grid16Sample> lane;
  {
    const std::lock_guard lock(mutex_);
    fleet = std::exchange(pending_.fleet, std::nullopt);
    replies = std::exchange(pending_.replies, {});
    if (!pending_.prohibition_mask_fed) {
      prohibition = std::exchange(pending_.prohibition_mask, std::nullopt);
    }
    if (!pending_.lane_mask_fed) {
      lane = std::exchange(pending_.lane_mask, std::nullopt);
    }
  }
  if (fleet) {
    feed->on_multi_robot(*fleet);
  }
  for (const auto& r : replies) {
    feed->on_ticket_reply(r);
  }
  const bool prohibition_fed = prohibition && feed->on_prohibition_mask(*prohibition);
  const bool lane_fed = lane && feed->on_lane_mask(*lane);
  // Back for the planning thread (it replans with them). No newer mask can have been queued
  // meanwhile: its handler waits on the route mutex held here.
  const std::lock_guard lock(mutex_);
  if (prohibition) {
    pending_.prohibition_mask = std::move(prohibition);
    pending_.prohibition_mask_fed = prohibition_fed;
  }
  if (lane) {
    pending_.lane_mask = std::move(lane);
    pending_.lane_mask_fed = lane_fed;
  }
}

}  // namespace amr::robot
