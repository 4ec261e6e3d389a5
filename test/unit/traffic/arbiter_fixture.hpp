#pragma once

#include <string>
#include <vector>

#include "amr/core/clock.hpp"
#include "amr/core/region.hpp"
#include "amr/traffic/region_arbiter.hpp"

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

}  // namespace amr::traffic::testing
