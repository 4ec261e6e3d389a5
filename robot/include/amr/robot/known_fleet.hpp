#pragma once

#include <string>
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
/// An entry no sample has named with its newest stamp or a newer one for forget_after() is
/// dropped: the server's heartbeat names every robot it knows at `relay_rate_hz`, so this is
/// a robot it no longer knows (or one whose stamps went back, taken afresh when named next).
/// Whole lists every time, with newer stamps (relay_radius_m 0, the simulator), give exactly
/// the newest list. Not thread-safe: the fleet feed's one writer owns it.
class KnownFleet {
 public:
  static constexpr core::Nanoseconds forget_after() { return std::chrono::seconds(5); }

  void merge(const std::vector<comm::FleetEntry>& sample, core::Nanoseconds now);
  /// Sorted by id.
  const std::vector<comm::FleetEntry>& entries() const noexcept { return entries_; }
  /// The entry of `robot_id`, or null.
  const comm::FleetEntry* find(const std::string& robot_id) const noexcept;

 private:
  std::vector<comm::FleetEntry> entries_;
  std::vector<core::Nanoseconds> heard_;  ///< parallel to entries_: last mentioned
};

}  // namespace amr::robot
