#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "amr/core/clock.hpp"
#include "amr/core/region.hpp"
#include "amr/traffic/region_arbiter.hpp"
#include "amr/traffic/ticket.hpp"

namespace amr::traffic {

struct RegionClientConfig {
  std::string robot_id;
  std::int32_t priority = 0;
  /// [ns] an unanswered reserve or release is sent again (with a new seq) after this long.
  core::Nanoseconds retry_after{core::from_seconds(1.0)};
  /// A request made from outside (request()) stands while the robot stays outside. With this
  /// set, it stands only while keep_for_route() says the route leads in: once that has not
  /// been said for this long, the request (or grant) is handed back. A robot whose new plan
  /// goes around the region, that makes way elsewhere or whose mission ended would otherwise
  /// hold it for ever, and every other robot would wait for it. 0 = off (clients that hold a
  /// region from outside on purpose, like `amr latency`'s observer).
  core::Nanoseconds off_route_release{0};
};

/// Where the robot stands with one region.
enum class GrantState : std::uint8_t {
  outside,      ///< centre outside the inflation region, nothing asked
  requesting,   ///< reserve sent, no answer yet
  queued,       ///< the server put the request in its queue
  granted,      ///< the robot holds the region: it may enter
  releasing,    ///< release sent, no answer yet
  unavailable,  ///< the server does not know the region (denied unknown_region)
};
std::string_view to_string(GrantState state) noexcept;

/// The AMR side of the paper's Algorithm 2, free of DDS.
///
/// When the robot's centre enters a region's inflation region it sends a reserve ticket and
/// may enter the region itself only once granted; when the centre leaves the inflation
/// region it sends a release. Unanswered tickets are re-sent with a new seq; after a server
/// restart, held and pending requests are re-asserted; `/region_state` is used to reconcile
/// (a grant the server lost is asked for again, a grant the robot no longer needs released).
/// The region filter layer reads `may_enter()` / `grant_states()`.
class RegionClient {
 public:
  /// `session` must increase across restarts of the robot (e.g. wall-clock ns at start).
  RegionClient(RegionClientConfig config, std::vector<core::Region> regions, std::uint64_t session);

  /// Feed every new pose (position [m]); returns the tickets to send.
  std::vector<Ticket> update(core::Vec2 position, core::Nanoseconds now);
  /// Asks for a region ahead of the inflation region (the robot waits at a stop target outside
  /// it, RegionEntryGuard). The request stands while the robot stays outside; once its centre
  /// has been inside, leaving releases as usual. Returns the reserve to send (none when the
  /// region is unknown or already requested / held).
  std::vector<Ticket> request(const std::string& region_id, core::Nanoseconds now);
  /// The robot's route ahead enters this region: a grant or request it has is kept through the
  /// next update() even if the centre has just left the inflation region, because leaving it
  /// backwards (a recovery back-up, a step aside at the mouth) is not passing through. Holds
  /// for one update only, so the navigation calls it every cycle its route still leads in;
  /// a robot that has passed through no longer does, and leaving releases as usual.
  void keep_for_route(std::string_view region_id) noexcept;
  /// Shutdown: releases every region held or asked for; returns the releases to send.
  std::vector<Ticket> release_all(core::Nanoseconds now);
  /// Feed every `/ticket_reply` (others' replies are ignored).
  std::vector<Ticket> on_reply(const TicketReply& reply, core::Nanoseconds now);
  /// Feed `/region_state`: reconciles the client's view with the server's.
  std::vector<Ticket> on_region_state(const std::vector<RegionStatus>& states,
                                      core::Nanoseconds now);
  /// The server's writers reappeared (restart): re-assert grants and pending requests.
  std::vector<Ticket> on_server_restarted(core::Nanoseconds now);
  /// New region definitions (from `/regions`); regions that vanished are forgotten.
  void set_regions(std::vector<core::Region> regions);

  GrantState state(const std::string& region_id) const;
  bool may_enter(const std::string& region_id) const {
    return state(region_id) == GrantState::granted;
  }
  std::optional<std::uint32_t> queue_place(const std::string& region_id) const;
  std::map<std::string, GrantState> grant_states() const;
  std::uint64_t session() const noexcept { return session_; }
  /// The server incarnation learnt from its replies (0 = none yet); sent in every ticket.
  std::uint64_t server_epoch() const noexcept { return server_epoch_; }
  const std::string& robot_id() const noexcept { return config_.robot_id; }

 private:
  struct Entry {
    core::Region region;
    GrantState state = GrantState::outside;
    std::uint64_t pending_seq = 0;  ///< seq of the last ticket sent for this region
    core::Nanoseconds sent_at{0};
    std::uint32_t place = 0;
    bool inside = false;    ///< centre in the inflation region at the last update
    bool wanted = false;    ///< requested from outside (request()); cleared once inside
    bool on_route = false;  ///< keep_for_route() since the last update()
    /// Since when the route has not led in (off_route_release), while wanted.
    std::optional<core::Nanoseconds> off_route_since = std::nullopt;
    /// When the current request began (first reserve since outside): re-sent reserves carry
    /// how long they have waited, so a restarted server rebuilds its queue in the old order.
    std::optional<core::Nanoseconds> asked_at = std::nullopt;
  };
  /// keep_state: re-assert without leaving `granted` (the robot may already be inside).
  Ticket make(Entry& e, TicketAction action, core::Nanoseconds now, bool keep_state = false);
  Entry* find(const std::string& region_id);
  const Entry* find(const std::string& region_id) const;

  RegionClientConfig config_;
  std::vector<Entry> entries_;
  std::uint64_t session_;
  std::uint64_t next_seq_ = 1;
  std::uint64_t server_epoch_ = 0;
  std::optional<core::Vec2> position_;
};

}  // namespace amr::traffic
