#include <string>
#include <string_view>

#include "amr/planning/dwa_planner.hpp"

// What a DWA cycle found, in words for the status and the logs (dwa_planner.cpp is the search).
namespace amr::planning {

std::string_view to_string(DwaStatus status) noexcept {
  switch (status) {
    case DwaStatus::ok:
      return "ok";
    case DwaStatus::goal_reached:
      return "goal reached";
    case DwaStatus::no_admissible_trajectory:
      return "no admissible trajectory";
    case DwaStatus::empty_path:
      return "no path pose inside the local costmap";
    case DwaStatus::pose_outside_costmap:
      return "robot outside the local costmap";
    case DwaStatus::invalid_input:
      return "invalid input (no costmap, or non-finite pose or velocity)";
  }
  return "unknown";
}

std::string_view to_string(Rejection reason) noexcept {
  switch (reason) {
    case Rejection::collision:
      return "collide with an obstacle";
    case Rejection::off_map:
      return "leave the local costmap";
    case Rejection::unknown:
      return "cross unknown space";
    case Rejection::unreachable:
      return "end where the path or goal cannot be reached";
    case Rejection::not_moving:
      return "do not move";
    case Rejection::against_lane:
      return "travel against a lane";
  }
  return "unknown";
}

Rejection DwaResult::main_rejection() const noexcept {
  std::size_t best = 0;
  for (std::size_t i = 1; i < rejected.size(); ++i) {
    if (rejected[i] > rejected[best]) {
      best = i;
    }
  }
  return static_cast<Rejection>(best);
}

std::string describe(const DwaResult& result) {
  std::string text(to_string(result.status));
  if (result.evaluated > 0 && result.status != DwaStatus::goal_reached) {
    text += ": " + std::to_string(result.admissible) + " of " + std::to_string(result.evaluated) +
            " trajectories admissible";
    for (std::size_t i = 0; i < result.rejected.size(); ++i) {
      if (result.rejected[i] > 0) {
        text += ", " + std::to_string(result.rejected[i]) + " " +
                std::string(to_string(static_cast<Rejection>(i)));
      }
    }
  }
  return text;
}

}  // namespace amr::planning
