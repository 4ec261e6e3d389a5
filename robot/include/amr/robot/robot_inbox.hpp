#pragma once

#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "amr/comm/ports.hpp"

namespace amr::robot {

/// Everything that arrived on the robot's comm port since the last drain.
struct InboxBatch {
  std::optional<comm::Grid8Sample> map;  ///< newest only (latched topics keep the last)
  std::optional<comm::Grid8Sample> prohibition_mask;
  std::optional<comm::Grid16Sample> lane_mask;
  std::optional<comm::RegionsSample> regions;
  std::optional<std::vector<comm::FleetEntry>> fleet;
  std::optional<std::vector<traffic::RegionStatus>> region_state;
  std::vector<traffic::TicketReply> replies;  ///< every reply, in arrival order
  std::vector<bool> server_presence;          ///< presence changes, in order
  std::vector<comm::Rejection> rejections;
};

/// The robot's side of the comm port: handlers (Fast DDS listener threads, or
/// InProcessBus::pump()) only append here under a short mutex; the planning thread drains it.
/// The control and costmap threads never touch it, so they never wait on this lock.
class RobotInbox {
 public:
  /// Handlers that fill this inbox, for RobotPort::start().
  comm::RobotHandlers handlers();

  /// Planning thread: takes everything queued so far.
  InboxBatch drain();

  /// Any thread: the newest map seen so far (start-up waits for it).
  std::optional<comm::Grid8Sample> latest_map() const;

 private:
  mutable std::mutex mutex_;
  InboxBatch pending_;
  std::optional<comm::Grid8Sample> latest_map_;
};

}  // namespace amr::robot
