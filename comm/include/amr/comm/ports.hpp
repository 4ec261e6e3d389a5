#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "amr/comm/security.hpp"
#include "amr/comm/topics.hpp"
#include "amr/core/grid.hpp"
#include "amr/core/pose.hpp"
#include "amr/core/region.hpp"
#include "amr/core/result.hpp"
#include "amr/traffic/region_arbiter.hpp"
#include "amr/traffic/ticket.hpp"

namespace amr::comm {

/// A robot's pose report (`/<robot>/pose`).
struct RobotPoseSample {
  std::string robot_id;
  core::Pose2 pose;           ///< [m, m, rad] map frame
  core::Twist2 twist;         ///< [m/s, rad/s]
  double radius_m = 0.3;      ///< [m] > 0
  std::int64_t stamp_ns = 0;  ///< [ns] CLOCK_REALTIME (or simulated time)
};

/// One robot on `/multi_robot`.
struct FleetEntry {
  RobotPoseSample pose;
  bool alive = true;  ///< false: liveliness lapsed; `pose` is the last known one
};

/// A grid topic's content (`/map`, `/prohibition_mask`: 8 bit; `/lane_mask`: 16 bit).
template <class T>
struct GridSample {
  core::Grid<T> grid;
  std::uint32_t version = 0;
  std::int64_t stamp_ns = 0;
};
using Grid8Sample = GridSample<std::uint8_t>;
using Grid16Sample = GridSample<std::uint16_t>;

struct RegionsSample {
  std::vector<core::Region> regions;
  std::uint32_t version = 0;
  std::int64_t stamp_ns = 0;
};

/// A message that failed validation on arrival; it was dropped, what came before stays.
struct Rejection {
  Topic topic = Topic::map;
  std::string reason;
};

struct ServerHandlers {
  std::function<void(const RobotPoseSample&)> on_pose;
  /// A robot's pose writer became alive / lost its liveliness.
  std::function<void(const std::string& robot_id, bool alive)> on_robot_liveliness;
  std::function<void(const traffic::Ticket&)> on_ticket;
  std::function<void(const Rejection&)> on_rejected;
  /// Secure participants only: a remote participant was authenticated (with its certificate
  /// subject) or rejected (with the reason).
  std::function<void(const RemoteIdentity&)> on_identity;
};

/// What the traffic server sends and receives. Handlers may run on another thread (Fast DDS
/// listener) or inside InProcessBus::pump(); they must not block.
class ServerPort {
 public:
  virtual ~ServerPort() = default;
  /// Installs the handlers and starts receiving. Call once, before watch_robot().
  virtual core::Status start(ServerHandlers handlers) = 0;
  /// Starts listening to `/<robot_id>/pose` (robots from the config or seen on `/ticket`).
  virtual core::Status watch_robot(const std::string& robot_id) = 0;
  virtual core::Status publish_map(const Grid8Sample& map) = 0;
  virtual core::Status publish_prohibition_mask(const Grid8Sample& mask) = 0;
  virtual core::Status publish_lane_mask(const Grid16Sample& mask) = 0;
  virtual core::Status publish_regions(const RegionsSample& regions) = 0;
  virtual core::Status publish_multi_robot(const std::vector<FleetEntry>& fleet,
                                           std::int64_t stamp_ns) = 0;
  /// `/<robot_id>/fleet`: its near list, or a delta (the robots that moved near it); a watched
  /// robot only, others are an error.
  virtual core::Status publish_robot_fleet(const std::string& robot_id,
                                           const std::vector<FleetEntry>& fleet,
                                           std::int64_t stamp_ns) = 0;
  virtual core::Status publish_ticket_reply(const traffic::TicketReply& reply) = 0;
  /// `/<robot>/ticket_reply` of reply.robot_id only. An error when that robot is not watched,
  /// the port was made without own ticket replies, or no reader has matched yet (a reply
  /// written then would reach nobody): the caller sends it on /ticket_reply instead.
  virtual core::Status publish_own_ticket_reply(const traffic::TicketReply& reply) = 0;
  virtual core::Status publish_region_state(const std::vector<traffic::RegionStatus>& states,
                                            std::int64_t stamp_ns) = 0;
};

struct RobotHandlers {
  std::function<void(const Grid8Sample&)> on_map;
  std::function<void(const Grid8Sample&)> on_prohibition_mask;
  std::function<void(const Grid16Sample&)> on_lane_mask;
  std::function<void(const RegionsSample&)> on_regions;
  /// `/multi_robot` (the whole fleet) and `/<robot>/fleet` (when the server's relay_radius_m
  /// is set: this robot's near list on the heartbeat, deltas between). Merge by id
  /// (robot::merge_fleet): a sample need not name every robot.
  std::function<void(const std::vector<FleetEntry>&)> on_multi_robot;
  /// `/ticket_reply` (every reply) and `/<robot>/ticket_reply` (this robot's, when the server
  /// sends them there): the region client ignores replies to others.
  std::function<void(const traffic::TicketReply&)> on_ticket_reply;
  std::function<void(const std::vector<traffic::RegionStatus>&)> on_region_state;
  /// The traffic server appeared (true) or went away (false); true after false = restart.
  std::function<void(bool present)> on_server_presence;
  std::function<void(const Rejection&)> on_rejected;
};

/// What an observer of the site reads (the dashboard): the server's topics, nothing written,
/// so it is invisible to the server and to the robots.
class SitePort {
 public:
  virtual ~SitePort() = default;
  /// Uses on_map, on_prohibition_mask, on_lane_mask, on_regions, on_multi_robot,
  /// on_region_state, on_server_presence and on_rejected (on_ticket_reply is never called).
  virtual core::Status start(RobotHandlers handlers) = 0;
};

/// What a robot sends and receives.
class RobotPort {
 public:
  virtual ~RobotPort() = default;
  virtual core::Status start(RobotHandlers handlers) = 0;
  virtual core::Status publish_pose(const RobotPoseSample& pose) = 0;
  virtual core::Status send_ticket(const traffic::Ticket& ticket) = 0;
  virtual const std::string& robot_id() const noexcept = 0;
};

}  // namespace amr::comm
