#include "amr/planning/region_entry.hpp"

#include <algorithm>
#include <utility>

namespace amr::planning {

std::string_view to_string(RegionEntryState state) noexcept {
  switch (state) {
    case RegionEntryState::clear:
      return "clear";
    case RegionEntryState::approaching:
      return "approaching region";
    case RegionEntryState::waiting:
      return "waiting for region ticket";
  }
  return "unknown";
}

RegionEntryGuard::RegionEntryGuard(double ticket_request_distance_m, double stop_tolerance_m,
                                   RequestTicket request_ticket)
    : request_distance_m_(ticket_request_distance_m),
      stop_tolerance_m_(stop_tolerance_m),
      request_ticket_(std::move(request_ticket)) {}

void RegionEntryGuard::set_plan(const GlobalPlan& plan, std::span<const RegionView> regions) {
  pending_.clear();
  next_ = 0;
  path_size_ = plan.poses.size();
  goal_ = plan.poses.empty() ? core::Pose2{} : plan.poses.back();
  for (const RegionStop& stop : plan.region_stops) {
    if (stop.region_index < regions.size() && regions[stop.region_index].region != nullptr) {
      pending_.push_back({stop, regions[stop.region_index].region, false});
    }
  }
}

RegionEntryDecision RegionEntryGuard::update(const core::Pose2& robot,
                                             const std::function<bool(std::size_t)>& held) {
  RegionEntryDecision d;
  d.path_end = path_size_ == 0 ? 0 : path_size_ - 1;
  d.target = goal_;
  // A region the robot holds is no longer a stop; skip every granted one in order.
  while (next_ < pending_.size() && held(pending_[next_].stop.region_index)) {
    ++next_;
  }
  for (std::size_t k = next_; k < pending_.size(); ++k) {
    const Pending& p = pending_[k];
    if (!held(p.stop.region_index) && p.region->contains(robot.position())) {
      d.violation = true;
    }
  }
  if (next_ == pending_.size()) {
    return d;
  }
  Pending& p = pending_[next_];
  d.region_id = p.region->id;
  d.path_end = p.stop.stop_index;
  d.target = p.stop.stop_pose;
  const double to_stop = core::distance(robot.position(), p.stop.stop_pose.position());
  if (!p.requested && to_stop <= std::max(request_distance_m_, stop_tolerance_m_)) {
    p.requested = true;
    ++requests_;
    if (request_ticket_) {
      request_ticket_(p.region->id);
    }
  }
  d.state = p.requested ? RegionEntryState::waiting : RegionEntryState::approaching;
  return d;
}

}  // namespace amr::planning
