#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "amr/core/clock.hpp"

namespace amr::traffic {

/// What a ticket asks for (paper, Algorithm 2: reserveRegion / releaseRegion).
enum class TicketAction : std::uint8_t { reserve, release };

/// A robot's request on `/ticket`.
///
/// `session` identifies one run of the robot's client (chosen at start-up, increasing across
/// restarts, e.g. its wall-clock start time in ns); `seq` increases with every ticket of a
/// session. Together they make duplicates and stale tickets recognisable.
struct Ticket {
  std::string robot_id;
  std::vector<std::string> region_ids;  ///< one or more; a reserve is all-or-nothing
  TicketAction action = TicketAction::reserve;
  std::uint64_t session = 0;
  std::uint64_t seq = 0;
  std::int32_t priority = 0;  ///< larger wins a contested region
  /// The server incarnation the robot last heard from (TicketReply::server_epoch); 0 = none
  /// yet. A server denies tickets addressed to another incarnation (stale_epoch), so tickets
  /// delivered after a restart are not executed twice.
  std::uint64_t server_epoch = 0;
  /// [ns] how long the robot has waited for these regions already (a request re-sent after a
  /// server restart keeps its place in the queue); 0 = a new request.
  core::Nanoseconds waited{0};
};

/// The answer on `/ticket_reply`.
enum class ReplyStatus : std::uint8_t {
  granted,   ///< the robot holds every region of the ticket
  queued,    ///< waiting; `queue_place` says how many requests are served first (1 = next)
  denied,    ///< rejected, nothing changed; `reason` and `detail` say why
  released,  ///< the robot no longer holds (or waits for) the regions
};

/// Why a ticket was denied or a grant ended without the robot asking.
enum class ReplyReason : std::uint8_t {
  none,
  unknown_region,    ///< a region id that is not configured
  stale_seq,         ///< seq (or session) older than one already handled
  duplicate,         ///< the same session and seq was already handled
  not_holder,        ///< release of a region the robot neither holds nor waits for
  invalid_ticket,    ///< empty robot id, no regions, repeated region ids
  operator_release,  ///< an operator released the region (`amr ctl release`)
  lost_outside,      ///< the holder was lost while outside the region's inflation region
  region_removed,    ///< the region disappeared from the configuration on reload
  storage_error,     ///< the journal could not be written; nothing changed, try again
  /// The ticket was addressed to an earlier incarnation of the server (sent before a
  /// restart, delivered after it): not executed; the robot asks again if it still wants to.
  stale_epoch,
  /// Queued only: the server has just started and decides nothing until it has heard from the
  /// robots (ArbiterConfig::restart_grace_s); set on `queued` replies during that time.
  restarting,
};

struct TicketReply {
  std::string robot_id;
  std::vector<std::string> region_ids;
  std::uint64_t session = 0;
  std::uint64_t seq = 0;  ///< the ticket answered; 0 for unsolicited releases
  ReplyStatus status = ReplyStatus::denied;
  ReplyReason reason = ReplyReason::none;
  std::uint32_t queue_place = 0;  ///< for queued: 1-based place among conflicting requests
  std::string detail;             ///< human-readable explanation
  /// [ns] CLOCK_REALTIME when the server wrote the reply (set at the DDS edge; 0 = unset)
  std::int64_t stamp_ns = 0;
  /// The answering server's incarnation (set by the server node; 0 = unset).
  std::uint64_t server_epoch = 0;
};

std::string_view to_string(TicketAction action) noexcept;
std::string_view to_string(ReplyStatus status) noexcept;
std::string_view to_string(ReplyReason reason) noexcept;

}  // namespace amr::traffic
