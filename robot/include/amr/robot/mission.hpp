#pragma once

#include <string_view>
#include <vector>

#include "amr/core/pose.hpp"

namespace amr::robot {

/// One step of what the robot has been asked to do, executed in order.
struct MissionStep {
  enum class Kind { go_to, dwell };
  Kind kind = Kind::go_to;
  core::Pose2 goal{};    ///< go_to: [m, m, rad] in the map frame
  double dwell_s = 0.0;  ///< dwell: stay put this long [s]
};

using Mission = std::vector<MissionStep>;

/// What the robot is doing, as `amr ctl status` and the simulator show it.
enum class NodeState {
  idle,                ///< no mission step left
  planning,            ///< asking the global planner for a route
  driving,             ///< following the plan with the DWA
  waiting_for_region,  ///< holding before a region until its ticket is granted
  dwelling,            ///< a dwell step
  recovering,          ///< a recovery step (rotate, back up, wait)
  waiting_for_robot,   ///< the way is blocked by another robot (waiting_for: its id)
  waiting_for_route,   ///< the route is blocked (an obstacle, robots out of sight): waiting
  failed,              ///< the goal is unreachable or its deadline passed; step abandoned
  stopped,             ///< the control loop holds the wheels (e-stop, fault, boot)
};

std::string_view to_string(NodeState state) noexcept;

}  // namespace amr::robot
