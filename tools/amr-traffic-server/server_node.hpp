#pragma once

#include <atomic>
#include <chrono>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>

#include "amr/comm/ports.hpp"
#include "amr/core/clock.hpp"
#include "amr/traffic/arbiter_journal.hpp"
#include "amr/traffic/fleet_relay.hpp"
#include "amr/traffic/map_distribution.hpp"
#include "amr/traffic/region_arbiter.hpp"
#include "amr/traffic/traffic_config.hpp"

namespace amr::tools {

/// The traffic management server: publishes map, masks and regions (transient-local),
/// relays poses to `/multi_robot`, runs the region arbiter on `/ticket`, answers `amr ctl`.
///
/// Port handlers (Fast DDS listener threads) only queue events and signal wake_fd(); one
/// thread calls process_events() / tick() / control(), so the arbiter and relay need no locks.
/// That thread sleeps on wake_fd() (and the control socket), so a pose or ticket is handled
/// as soon as it arrives, not at the next poll period.
class TrafficServerNode {
 public:
  TrafficServerNode(traffic::TrafficConfig config, traffic::MapSources sources,
                    comm::ServerPort& port, const core::Clock& clock);
  ~TrafficServerNode();
  TrafficServerNode(const TrafficServerNode&) = delete;
  TrafficServerNode& operator=(const TrafficServerNode&) = delete;

  /// Loads files, restores the journal, publishes everything. An error here is fatal.
  core::Status start();
  /// Handles every queued event (tickets, poses, liveliness); returns how many.
  std::size_t process_events();
  /// Publishes `/multi_robot` when the heartbeat period has passed or a coalesced
  /// (rate-capped) relay is due; runs the arbiter's timers.
  void tick();
  /// Readable (an eventfd) while events are queued: poll it next to the control socket.
  int wake_fd() const noexcept { return wake_fd_; }
  /// How long the event thread may sleep without missing a due relay (at most `limit`).
  std::chrono::milliseconds idle_timeout(std::chrono::milliseconds limit) const;
  /// One `amr ctl` request: "status", "release REGION", "reload". Reply starts ok / error.
  std::string control(const std::string& request);
  /// Re-reads the files and republishes what changed (SIGHUP, `amr ctl reload`).
  std::string reload();

  const traffic::RegionArbiter& arbiter() const noexcept { return *arbiter_; }
  const traffic::FleetRelay& relay() const noexcept { return relay_; }
  std::uint64_t epoch() const noexcept { return epoch_; }
  /// Logs every ticket, and every grant the arbiter's timer makes, to stderr with the time
  /// since start (`--log-tickets`; off by default: a busy site sends many tickets).
  void set_log_tickets(bool on) noexcept { log_tickets_ = on; }
  /// Handles tickets (and liveliness changes, in their order with the tickets) ahead of the
  /// poses already queued (the server process: a ticket's round trip then does not grow with
  /// the fleet's pose rate). Off, events are handled in arrival order, which the lockstep
  /// simulator needs to be repeatable. Call before start() (the port's threads read it).
  void set_tickets_first(bool on) noexcept { tickets_first_ = on; }

 private:
  /// pose: may be overtaken by tickets; other (liveliness, rejections, identities): never.
  enum class EventKind { pose, ticket, other };
  void post(EventKind kind, std::function<void()> event);
  /// The next event to run (empty: none); `tickets_only`: only a ticket allowed to go now.
  std::function<void()> next_event(bool tickets_only);
  /// Handles the tickets queued meanwhile (set_tickets_first) between the writes of a long
  /// relay (a heartbeat's hundred near lists), so a ticket waits for one write, not all.
  void serve_urgent();
  void on_ticket(const traffic::Ticket& t);
  void send(const std::vector<traffic::TicketReply>& replies);
  void publish_region_state_if_changed();
  void publish_region_state();
  /// Logs what the restart grace decided and its end (`was_in_grace`: before the event).
  void log_grace(bool was_in_grace);
  void on_rejected(const comm::Rejection& r);
  /// `heartbeat`: the periodic relay (the whole fleet on /multi_robot, every near list);
  /// otherwise the event-driven one (with relay_radius_m: the deltas of near_moved_).
  void publish_fleet(core::Nanoseconds now, bool heartbeat);
  /// `was`: where the robot was before this pose (none for its first).
  void relay_new_pose(const std::string& robot_id, std::optional<core::Vec2> was);
  /// relay_radius_m: sends each robot in near_moved_ the entries of the robots that moved
  /// near it (a delta: robots merge entries by id), unless the cap holds them back.
  void flush_near_moved(core::Nanoseconds now);
  void publish_changes(const traffic::MapDistribution::Changes& changes);
  void watch(const std::string& robot_id);
  void on_identity(const comm::RemoteIdentity& r);
  std::string status() const;
  static std::int64_t wall_ns();

  traffic::TrafficConfig config_;
  comm::ServerPort* port_;
  const core::Clock* clock_;
  traffic::MapDistribution distribution_;
  std::unique_ptr<traffic::FileJournalStorage> storage_;
  std::unique_ptr<traffic::ArbiterJournal> journal_;
  std::unique_ptr<traffic::RegionArbiter> arbiter_;
  traffic::FleetRelay relay_;
  std::set<std::string> watched_;
  /// Secure site: remote participants by announced name (authenticated subject or rejection).
  std::map<std::string, comm::RemoteIdentity> identities_;
  /// When each not-yet-authenticated participant was first seen (a handshake that fails,
  /// e.g. a foreign CA, is not reported by Fast DDS: it just never completes).
  std::map<std::string, core::Nanoseconds> pending_since_;
  void expire_pending_identities();
  std::uint64_t published_state_version_ = 0;
  std::uint64_t epoch_ = 0;  ///< this run's incarnation (TicketReply::server_epoch)
  core::Nanoseconds started_at_{0};
  std::map<std::string, std::uint64_t> rejected_;  ///< ROS topic name -> samples rejected
  core::Nanoseconds next_relay_{0};                ///< heartbeat due
  core::Nanoseconds next_capped_relay_{0};         ///< earliest event-driven relay under the cap
  bool relay_pending_ = false;                     ///< a pose waits for the capped relay
  core::Nanoseconds next_state_{0};  ///< earliest /region_state under region_state_max_rate_hz
  /// relay_radius_m: robot -> the robots that moved near it since its last list or delta.
  std::map<std::string, std::set<std::string>> near_moved_;
  core::Nanoseconds near_pending_since_{0};  ///< when near_moved_ became non-empty
  /// A drain longer than this sends the deltas gathered so far before going on.
  static constexpr core::Nanoseconds kNearFlushAfter = std::chrono::milliseconds(2);
  bool log_tickets_ = false;
  bool tickets_first_ = false;
  int wake_fd_ = -1;
  std::mutex events_mutex_;
  struct QueuedEvent {
    std::function<void()> run;
    std::uint64_t seq = 0;  ///< arrival order
  };
  std::uint64_t next_event_seq_ = 0;
  std::deque<QueuedEvent> events_;
  std::deque<QueuedEvent> urgent_;           ///< tickets with set_tickets_first()
  std::deque<std::uint64_t> barriers_;       ///< seqs of the `other` events in events_, in order
  std::atomic<bool> urgent_waiting_{false};  ///< urgent_ is not empty (checked between writes)
};

}  // namespace amr::tools
