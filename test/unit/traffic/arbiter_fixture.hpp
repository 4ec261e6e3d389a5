#pragma once

#include <string>
#include <vector>

#include "amr/core/clock.hpp"
#include "amr/core/region.hpp"
#include "amr/traffic/region_arbiter.hpp"
#include "amr/traffic/ticket.hpp"

namespace amr::traffic::testing {

/// A square region [x0, x0 + size] x [0, size] with the given margin.
inline core::Region square_region(const std::string& id, double x0, double size = 2.0,
                                  double margin = 0.5) {
  const std::vector<core::Vec2> pts{{x0, 0.0}, {x0 + size, 0.0}, {x0 + size, size}, {x0, size}};
  return core::Region{id, core::ConvexPolygon::from_points(pts).value(), margin, {}};
}

/// Regions "a", "b", "c" side by side, 10 m apart.
inline std::vector<core::Region> three_regions() {
  return {square_region("a", 0.0), square_region("b", 10.0), square_region("c", 20.0)};
}

inline Ticket reserve(const std::string& robot, std::vector<std::string> regions, std::uint64_t seq,
                      std::int32_t priority = 0, std::uint64_t session = 1) {
  return Ticket{robot, std::move(regions), TicketAction::reserve, session, seq, priority};
}

inline Ticket release(const std::string& robot, std::vector<std::string> regions, std::uint64_t seq,
                      std::uint64_t session = 1) {
  return Ticket{robot, std::move(regions), TicketAction::release, session, seq, 0};
}

/// Positions relative to region "a" of three_regions() (x 0..2, margin 0.5).
inline constexpr core::Vec2 kFar{-5.0, 1.0};       ///< outside "a" and its margin
inline constexpr core::Vec2 kInMargin{-0.3, 1.0};  ///< in the inflation region, not the hull
inline constexpr core::Vec2 kInside{1.0, 1.0};

/// The server's answer to `t` (the client matches robot, session and seq).
inline TicketReply reply_to(const Ticket& t, ReplyStatus status, std::uint32_t place = 0) {
  TicketReply r;
  r.robot_id = t.robot_id;
  r.region_ids = t.region_ids;
  r.session = t.session;
  r.seq = t.seq;
  r.status = status;
  r.queue_place = place;
  return r;
}

}  // namespace amr::traffic::testing
