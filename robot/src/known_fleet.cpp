#include "amr/robot/known_fleet.hpp"

#include <algorithm>

namespace amr::robot {
namespace {

/// Where `id` is or would go in `entries` (sorted by id).
std::size_t slot(const std::vector<comm::FleetEntry>& entries, const std::string& id) {
  const auto it = std::lower_bound(
      entries.begin(), entries.end(), id,
      [](const comm::FleetEntry& e, const std::string& key) { return e.pose.robot_id < key; });
  return static_cast<std::size_t>(it - entries.begin());
}

struct Merged {
  std::size_t at = 0;  ///< index of the robot's entry
  bool added = false;  ///< it was new
  bool taken = false;  ///< `e` is now the entry (added, or the same or a newer stamp)
};

/// Puts `e` into `into` (see merge_fleet).
Merged merge_one(std::vector<comm::FleetEntry>& into, const comm::FleetEntry& e) {
  const std::size_t at = slot(into, e.pose.robot_id);
  if (at < into.size() && into[at].pose.robot_id == e.pose.robot_id) {
    if (e.pose.stamp_ns < into[at].pose.stamp_ns) {
      return {at, false, false};
    }
    into[at] = e;
    return {at, false, true};
  }
  into.insert(into.begin() + static_cast<std::ptrdiff_t>(at), e);
  return {at, true, true};
}

}  // namespace

const comm::FleetEntry* KnownFleet::find(const std::string& robot_id) const noexcept {
  const std::size_t at = slot(entries_, robot_id);
  return at < entries_.size() && entries_[at].pose.robot_id == robot_id ? &entries_[at] : nullptr;
}

void merge_fleet(std::vector<comm::FleetEntry>& into, const std::vector<comm::FleetEntry>& sample) {
  for (const auto& e : sample) {
    (void)merge_one(into, e);
  }
}

void KnownFleet::merge(const std::vector<comm::FleetEntry>& sample, core::Nanoseconds now) {
  for (const auto& e : sample) {
    const Merged m = merge_one(entries_, e);
    if (m.added) {
      heard_.insert(heard_.begin() + static_cast<std::ptrdiff_t>(m.at), now);
    }
    // Only a taken entry counts as heard of: one whose stamps went back (a robot restarted
    // with an earlier clock) is forgotten after forget_after(), then taken afresh.
    if (m.taken) {
      heard_[m.at] = now;
    }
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
