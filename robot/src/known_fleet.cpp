#include "amr/robot/known_fleet.hpp"

#include <algorithm>
#include <utility>

namespace amr::robot {
namespace {

/// Where `id` is or would go in `entries` (sorted by id).
std::size_t slot(const std::vector<comm::FleetEntry>& entries, const std::string& id) {
  const auto it = std::lower_bound(
      entries.begin(), entries.end(), id,
      [](const comm::FleetEntry& e, const std::string& key) { return e.pose.robot_id < key; });
  return static_cast<std::size_t>(it - entries.begin());
}

/// Puts `e` into `into` (see merge_fleet); returns its index and whether it was added.
std::pair<std::size_t, bool> merge_one(std::vector<comm::FleetEntry>& into,
                                       const comm::FleetEntry& e) {
  const std::size_t at = slot(into, e.pose.robot_id);
  if (at < into.size() && into[at].pose.robot_id == e.pose.robot_id) {
    if (e.pose.stamp_ns >= into[at].pose.stamp_ns) {
      into[at] = e;
    }
    return {at, false};
  }
  into.insert(into.begin() + static_cast<std::ptrdiff_t>(at), e);
  return {at, true};
}

}  // namespace

void merge_fleet(std::vector<comm::FleetEntry>& into, const std::vector<comm::FleetEntry>& sample) {
  for (const auto& e : sample) {
    (void)merge_one(into, e);
  }
}

void KnownFleet::merge(const std::vector<comm::FleetEntry>& sample, core::Nanoseconds now) {
  for (const auto& e : sample) {
    const auto [at, added] = merge_one(entries_, e);
    if (added) {
      heard_.insert(heard_.begin() + static_cast<std::ptrdiff_t>(at), now);
    }
    heard_[at] = now;
  }
  std::size_t kept = 0;
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    if (now - heard_[i] <= forget_after()) {
      if (kept != i) {  // a self-move would empty the id
        entries_[kept] = std::move(entries_[i]);
        heard_[kept] = heard_[i];
      }
      ++kept;
    }
  }
  entries_.resize(kept);
  heard_.resize(kept);
}

}  // namespace amr::robot
