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
  /// The masks above are already in the costmap layers (an InboxFeed took them on the
  /// listener thread); the planning thread only replans with them.
  bool prohibition_mask_fed = false;
  bool lane_mask_fed = false;
  std::optional<comm::RegionsSample> regions;
  std::optional<std::vector<comm::FleetEntry>> fleet;
  std::optional<std::vector<traffic::RegionStatus>> region_state;
  std::vector<traffic::TicketReply> replies;  ///< every reply, in arrival order
  std::vector<bool> server_presence;          ///< presence changes, in order
  std::vector<comm::Rejection> rejections;
};

/// Takes cost-relevant messages on the listener thread, bypassing the planning thread's
/// drain (amrd: RobotNode feeds its costmap layers at once). Each method is called by one
/// thread at a time (RobotInbox serializes per topic), so a layer's input port keeps one
/// writer even when Fast DDS delivers a topic on more than one receive thread.
class InboxFeed {
 public:
  virtual ~InboxFeed() = default;
  virtual void on_multi_robot(const std::vector<comm::FleetEntry>& fleet) = 0;
  virtual void on_ticket_reply(const traffic::TicketReply& reply) = 0;
  /// Returns true when the mask went into the layers (the planning thread still gets it, to
  /// replan; false: it queues as without a feed).
  virtual bool on_prohibition_mask(const comm::Grid8Sample& mask) = 0;
  virtual bool on_lane_mask(const comm::Grid16Sample& mask) = 0;
};

/// The robot's side of the comm port: handlers (Fast DDS listener threads, or
/// InProcessBus::pump()) only append here under a short mutex; the planning thread drains it.
/// The control and costmap threads never touch it, so they never wait on this lock.
///
/// With a feed attached (amrd's threads), fleet poses, ticket replies and masks go to the
/// feed on the listener thread instead of waiting for the next drain. Without one (lockstep
/// simulation, start-up, shutdown) everything queues, so the simulator's step order decides
/// when an input takes effect, as before.
class RobotInbox {
 public:
  /// Handlers that fill this inbox, for RobotPort::start().
  comm::RobotHandlers handlers();

  /// Planning thread: takes everything queued so far.
  InboxBatch drain();

  /// Any thread: the newest map seen so far (start-up waits for it).
  std::optional<comm::Grid8Sample> latest_map() const;

  /// Routes fleet poses, replies and masks to `feed` from now on; what is queued of them is
  /// handed to it first, on the calling thread (so a later drain never applies an older mask
  /// over a newer one the feed took). Null detaches; returns once no handler is still inside
  /// the previous feed, so the caller may destroy it.
  void attach(InboxFeed* feed);

 private:
  // One mutex per routed topic: a handler holds its own while it calls the feed, so a large
  // mask being copied into the layers never holds back a fleet pose. attach() takes all four
  // (in this order), then mutex_.
  enum Route { route_fleet, route_reply, route_prohibition, route_lane, route_count };

  mutable std::mutex mutex_;
  InboxBatch pending_;
  std::optional<comm::Grid8Sample> latest_map_;
  std::mutex route_mutex_[route_count];
  InboxFeed* feed_ = nullptr;  // written under every route mutex, read under one
};

}  // namespace amr::robot
