#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "amr/core/clock.hpp"
#include "amr/core/region.hpp"
#include "amr/core/result.hpp"
#include "amr/traffic/arbiter_journal.hpp"
#include "amr/traffic/ticket.hpp"

namespace amr::traffic {

struct ArbiterConfig {
  /// [priority / s] how fast a waiting request gains rank. Two requests' order depends on
  /// (priority - ageing * request time), so a robot with priority p waiting since t is served
  /// before any request of priority p + d made after t + d / ageing: nobody starves.
  double ageing_per_s = 0.1;
  /// [s] a free region is granted only once its oldest waiting request is this old, so
  /// requests that arrive nearly together (two robots reaching a corridor at once) are
  /// decided by priority rather than by network order. 0 = first come, first served.
  double contention_window_s = 0.0;
  /// [s] after start (begin_grace()), grant nothing for up to this long, until every expected
  /// robot has reported its pose: a robot whose centre is inside a region then counts as its
  /// holder, so a restart without journaled state cannot hand a region to a second robot while
  /// the one that held it is still inside. Requests meanwhile are queued (reason restarting);
  /// a robot's request for regions it already holds is granted at once. The grace also waits
  /// for the pose of every robot that asks (the holder of a region may be among them), up to
  /// twice this long. 0 = no grace.
  double restart_grace_s = 0.0;
  /// [s] the most of a re-sent request's `Ticket::waited` that counts towards its age (a
  /// request re-sent after a restart keeps its place; a wild value cannot jump the queue by
  /// more than this).
  double max_waited_s = 600.0;
};

/// One region as shown on `/region_state` and by `amr ctl status`.
struct RegionStatus {
  std::string region_id;
  std::string holder;               ///< robot id, empty when free
  bool holder_lost = false;         ///< the holder's liveliness lapsed: "held by a lost robot"
  bool holder_unconfirmed = false;  ///< restored from the journal, holder not heard from yet
  std::vector<std::string> queue;   ///< waiting robots, next first
  friend bool operator==(const RegionStatus&, const RegionStatus&) = default;
};

/// The region filter server (paper, Algorithm 2), free of DDS and deterministic.
///
/// Rules: at most one holder per region, ever. A reserve of several regions is granted whole
/// or queued whole. Waiting requests are ranked by priority, then request time, with ageing
/// (ArbiterConfig); a request also keeps lower-ranked ones off the regions it waits for, so a
/// multi-region request is not starved by single-region ones. A holder whose liveliness is
/// lost keeps its regions ("held by a lost robot") until its last known position is outside
/// the region's inflation region, it comes back and releases, or an operator releases.
/// Duplicate, stale and malformed tickets are denied and change nothing.
///
/// With a journal, every change is durable before the answer leaves: a failed write denies
/// the ticket and leaves the state as it was. Not thread-safe: one thread (the server's
/// ticket handler) owns it.
class RegionArbiter {
 public:
  RegionArbiter(ArbiterConfig config, std::vector<core::Region> regions, const core::Clock& clock,
                ArbiterJournal* journal = nullptr);

  /// Rebuilds holders and ticket cursors from the journal. Restored holders count as
  /// unconfirmed and not alive until they are heard from (ticket or liveliness). Holders of
  /// regions no longer configured are dropped (listed in the returned replay's problem text).
  core::Result<JournalReplay> restore();

  /// Starts the restart grace (ArbiterConfig::restart_grace_s) now: no grants until each of
  /// `expected_robots` and each restored holder has reported its pose, or the grace has run
  /// out. Call once, after restore(). Nothing happens when restart_grace_s is 0.
  void begin_grace(const std::vector<std::string>& expected_robots);
  /// True while the restart grace holds grants back.
  bool in_grace() const noexcept { return grace_; }
  /// Robots still to be heard from before the grace can end early (sorted).
  std::vector<std::string> grace_waiting_for() const;
  /// What the grace decided from poses since the last call ("amr_a is inside narrow: holds
  /// it (restart)"), for the server's log.
  std::vector<std::string> take_notes() { return std::exchange(notes_, {}); }

  /// The server's incarnation: a ticket whose `server_epoch` is non-zero and differs was
  /// addressed to an earlier run and is denied (stale_epoch). 0 = no check.
  void set_epoch(std::uint64_t epoch) noexcept { epoch_ = epoch; }
  std::uint64_t epoch() const noexcept { return epoch_; }

  /// Handles one `/ticket`; returns the replies to send (the answer to this ticket first,
  /// then grants or place changes it caused for others).
  std::vector<TicketReply> handle(const Ticket& ticket);

  /// Periodic (the server's tick): grants requests whose contention window has passed; ends
  /// the restart grace when it has run out.
  std::vector<TicketReply> tick();
  /// Liveliness of a robot's pose writer (the fleet relay reports it).
  std::vector<TicketReply> set_robot_alive(const std::string& robot_id, bool alive);
  /// Last known position of a robot [m], used when it is lost. During the restart grace a
  /// robot whose centre is inside a free region becomes its holder, and the grace ends once
  /// every expected robot has been heard from.
  std::vector<TicketReply> update_robot_position(const std::string& robot_id, core::Vec2 position);

  /// Operator release (`amr ctl release REGION`): frees the region whoever holds it.
  core::Result<std::vector<TicketReply>> operator_release(const std::string& region_id);

  /// New region definitions (reload). Holders of removed regions are released and requests
  /// naming them denied, with reason region_removed.
  std::vector<TicketReply> set_regions(std::vector<core::Region> regions);

  std::vector<RegionStatus> region_states() const;
  std::optional<std::string> holder_of(const std::string& region_id) const;
  bool is_alive(const std::string& robot_id) const;
  /// Increments on every change of holders, queue or liveliness (publish region_state then).
  std::uint64_t version() const noexcept { return version_; }
  const std::vector<core::Region>& regions() const noexcept { return regions_; }

 private:
  struct Waiter {
    std::string robot_id;
    std::vector<std::string> region_ids;
    std::uint64_t session = 0;
    std::uint64_t seq = 0;
    std::int32_t priority = 0;
    core::Nanoseconds requested_at{0};
    std::uint64_t order = 0;  ///< arrival counter, the last tie-breaker
    std::uint32_t reported_place = 0;
  };
  struct RobotInfo {
    TicketCursor cursor;
    bool has_cursor = false;
    bool alive = true;
    bool unconfirmed = false;
    std::optional<core::Vec2> position;
  };
  struct State {
    std::map<std::string, std::string> holders;  ///< region id -> robot id
    std::vector<Waiter> queue;                   ///< kept sorted by rank
    std::map<std::string, RobotInfo> robots;
    std::uint64_t next_order = 0;
  };

  const core::Region* find_region(const std::string& id) const;
  std::optional<TicketReply> validate(const Ticket& ticket) const;
  TicketReply deny(const Ticket& t, ReplyReason reason, std::string detail) const;
  void reserve(const Ticket& t, std::vector<TicketReply>& out);
  void release(const Ticket& t, std::vector<TicketReply>& out);
  void free_region(const std::string& region_id);
  void grant(const std::string& region_id, const std::string& robot_id);
  /// Grants what can be granted, in rank order; appends grants and changed places to `out`.
  void serve_queue(std::vector<TicketReply>& out);
  std::uint32_t place_of(std::size_t index) const;
  void sort_queue();
  void release_lost_outside(const std::string& robot_id, std::vector<TicketReply>& out);
  /// Journals pending_ and bumps the version; on failure restores `backup`.
  bool commit(State backup);
  /// During the grace: `robot_id` at `position` holds every free region it is inside.
  void adopt_by_position(const std::string& robot_id, core::Vec2 position);
  /// Ends the grace when it has run out or nobody is left to hear from.
  bool grace_over() const;

  ArbiterConfig config_;
  std::vector<core::Region> regions_;
  const core::Clock* clock_;
  ArbiterJournal* journal_;
  State state_;
  std::vector<JournalRecord> pending_;
  std::uint64_t version_ = 0;
  std::uint64_t epoch_ = 0;
  bool grace_ = false;
  bool grace_named_ = false;  ///< someone to hear from: the grace may end early
  core::Nanoseconds grace_until_{0};
  /// The grace outlasts grace_until_ while a robot that asked has not reported its pose, but
  /// never this: a robot that asks and never reports cannot hold every grant back.
  core::Nanoseconds grace_hard_until_{0};
  std::vector<std::string> grace_expected_;  ///< sorted; erased as each is heard from
  std::vector<std::string> notes_;
};

}  // namespace amr::traffic
