#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "amr/core/grid.hpp"
#include "amr/core/lane_rule.hpp"
#include "amr/core/pose.hpp"
#include "amr/core/region.hpp"

namespace amr::planning {

/// Why a global plan failed (or ok).
enum class PlanStatus {
  ok,
  invalid_input,      ///< NaN pose, empty costmap, lane mask of another geometry
  start_outside_map,  ///< the start lies outside the costmap
  goal_outside_map,   ///< the goal lies outside the costmap
  goal_blocked,       ///< the goal cell is lethal / unknown (as configured) / in an avoided region
  no_path,            ///< every route is blocked
};

std::string_view to_string(PlanStatus status) noexcept;

/// What to do with a region the robot does not hold.
enum class RegionPolicy {
  stop,   ///< plan through it, mark a stop point before its inflation region
  avoid,  ///< its inflation region is not traversable
};

/// A region the route crosses, seen by this robot: `held` when it owns the region's ticket.
struct RegionView {
  const core::Region* region = nullptr;
  bool held = false;
};

/// Where the route enters a region the robot does not hold and where it has to wait.
struct RegionStop {
  std::size_t region_index = 0;  ///< index into the request's `regions`
  std::size_t entry_index = 0;   ///< first path pose inside the region's inflation region
  std::size_t exit_index = 0;    ///< first path pose after it (poses.size() when the goal is in)
  std::size_t stop_index = 0;    ///< last path pose at least the stop distance outside
  core::Pose2 stop_pose{};       ///< the wait target: poses[stop_index] or a wait point [m, rad]
  /// stop_pose is off the path: one of the region's wait points, or a spot beside the path
  /// (GlobalPlannerParams::wait_offset_m); the robot re-plans from there once granted.
  bool at_wait_point = false;
};

/// A global plan in the costmap's world frame.
struct GlobalPlan {
  std::vector<core::Pose2> poses;        ///< start ... goal, about one cell apart [m, rad]
  std::vector<RegionStop> region_stops;  ///< ordered along the path
  std::vector<std::uint32_t> grid_path;  ///< the A* cell indices before smoothing
  double cost = 0.0;                     ///< sum of the A* edge costs along grid_path
  std::size_t expanded = 0;              ///< cells A* closed
  /// The goal cell was blocked: the plan ends at the nearest traversable cell within the
  /// goal tolerance instead (poses.back()), with the goal's yaw.
  bool goal_substituted = false;

  void clear() noexcept {
    poses.clear();
    region_stops.clear();
    grid_path.clear();
    cost = 0.0;
    expanded = 0;
    goal_substituted = false;
  }
};

/// Another robot where it stands now: a wait spot closer than `clearance_m` to it is taken.
struct Occupant {
  core::Vec2 position{};
  double clearance_m = 0.0;  ///< [m] its radius plus the planning robot's
};

/// One planning query. The grids are borrowed for the call only.
struct PlanRequest {
  core::Pose2 start{};
  core::Pose2 goal{};
  const core::Grid<std::uint8_t>* costs = nullptr;   ///< Nav2 cost values, required
  const core::Grid<std::uint16_t>* lanes = nullptr;  ///< lane mask, same geometry, optional
  std::span<const RegionView> regions{};
  /// Other robots: wait points and side spots they stand on are not chosen (a plan on the
  /// static map, which shows no robots, would send the robot to one and it would stop short
  /// of it, in the region's mouth).
  std::span<const Occupant> occupants{};
};

}  // namespace amr::planning
