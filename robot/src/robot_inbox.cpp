#include "amr/robot/robot_inbox.hpp"

#include <utility>

namespace amr::robot {

comm::RobotHandlers RobotInbox::handlers() {
  comm::RobotHandlers h;
  h.on_map = [this](const comm::Grid8Sample& m) {
    const std::lock_guard lock(mutex_);
    pending_.map = m;
    latest_map_ = m;
  };
  h.on_prohibition_mask = [this](const comm::Grid8Sample& m) {
    const std::lock_guard lock(mutex_);
    pending_.prohibition_mask = m;
  };
  h.on_lane_mask = [this](const comm::Grid16Sample& m) {
    const std::lock_guard lock(mutex_);
    pending_.lane_mask = m;
  };
  h.on_regions = [this](const comm::RegionsSample& r) {
    const std::lock_guard lock(mutex_);
    pending_.regions = r;
  };
  h.on_multi_robot = [this](const std::vector<comm::FleetEntry>& fleet) {
    const std::lock_guard lock(mutex_);
    pending_.fleet = fleet;
  };
  h.on_ticket_reply = [this](const traffic::TicketReply& reply) {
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

}  // namespace amr::robot
