#pragma once

#include <cstddef>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "amr/core/pose.hpp"
#include "amr/planning/global_plan.hpp"

namespace amr::planning {

enum class RegionEntryState {
  clear,        ///< no region ahead that the robot does not hold: follow the plan to its goal
  approaching,  ///< driving to the stop target before a region it does not hold
  waiting,      ///< ticket requested; holding at (or driving to) the stop target
};

std::string_view to_string(RegionEntryState state) noexcept;

/// What the local planner should do this cycle.
struct RegionEntryDecision {
  RegionEntryState state = RegionEntryState::clear;
  /// Follow the plan up to (and including) this pose index, then `target`.
  std::size_t path_end = 0;
  core::Pose2 target{};          ///< the stop target, or the plan's goal when clear
  std::string_view region_id{};  ///< the region being waited for (empty when clear)
  /// The robot's centre is inside a region it does not hold: stop at once and report.
  bool violation = false;
};

/// The region-entry behaviour (the robot side of the paper's Algorithm 2), as pure logic.
///
/// Approaching a region it does not hold, the robot is sent to the plan's stop target (before
/// the inflation region, or a configured wait point), asks for the ticket once through the
/// `request_ticket` port when within `ticket_request_distance_m` of it, and continues only
/// when the region shows up as held. It never targets a point inside a region it does not
/// hold. Release on leaving is the region client's job (it watches the inflation region).
class RegionEntryGuard {
 public:
  using RequestTicket = std::function<void(const std::string& region_id)>;

  RegionEntryGuard(double ticket_request_distance_m, double stop_tolerance_m,
                   RequestTicket request_ticket);

  /// A new plan (and the regions it was planned against; kept by pointer, must outlive the
  /// plan). Allocates: call on a new plan, not per cycle.
  void set_plan(const GlobalPlan& plan, std::span<const RegionView> regions);

  /// One cycle: `held(i)` is the current holding of the plan's regions (by request index).
  RegionEntryDecision update(const core::Pose2& robot,
                             const std::function<bool(std::size_t)>& held);

  /// Tickets requested so far (by region id), for tests and diagnostics.
  std::size_t requests() const noexcept { return requests_; }

 private:
  struct Pending {
    RegionStop stop;
    const core::Region* region = nullptr;
    bool requested = false;
  };
  double request_distance_m_;
  double stop_tolerance_m_;
  RequestTicket request_ticket_;
  std::vector<Pending> pending_;
  std::size_t next_ = 0;
  std::size_t path_size_ = 0;
  core::Pose2 goal_{};
  std::size_t requests_ = 0;
};

}  // namespace amr::planning
