#pragma once

#include <vector>

#include "amr/comm/ports.hpp"
#include "amr/core/clock.hpp"

namespace amr::robot {

/// Merges `sample` into `into` by robot id, keeping `into` sorted by id: an entry replaces
/// the one it names when its stamp is the same or newer (the same stamp may bring a
/// liveliness change), a robot not yet in `into` is added. Why merge, not replace: with
/// `relay_radius_m` the server sends near lists and deltas (only the robots that moved near
/// this one), so one sample is not the whole picture.
void merge_fleet(std::vector<comm::FleetEntry>& into, const std::vector<comm::FleetEntry>& sample);

/// The other robots as every fleet sample so far told them (`/multi_robot`, `/<robot>/fleet`).
/// An entry no sample has mentioned for forget_after() is dropped: the server's heartbeat
/// mentions every robot it knows at `relay_rate_hz`, so this is a robot it no longer knows.
/// A whole list every time (relay_radius_m 0, the simulator) gives exactly that list.
/// Not thread-safe: the fleet feed's one writer owns it.
class KnownFleet {
 public:
  static constexpr core::Nanoseconds forget_after() { return std::chrono::seconds(5); }

  void merge(const std::vector<comm::FleetEntry>& sample, core::Nanoseconds now);
  /// Sorted by id.
  const std::vector<comm::FleetEntry>& entries() const noexcept { return entries_; }

 private:
  std::vector<comm::FleetEntry> entries_;
  std::vector<core::Nanoseconds> heard_;  ///< parallel to entries_: last mentioned
};

}  // namespace amr::robot
