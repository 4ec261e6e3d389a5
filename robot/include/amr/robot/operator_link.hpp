#pragma once

#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "amr/comm/robot_ops.hpp"
#include "amr/core/grid.hpp"
#include "amr/localization/laser_scan.hpp"
#include "amr/robot/robot_node.hpp"

namespace amr::robot {

/// Why `goal` cannot be driven to on `map`, or ok: finite, inside the map, on a cell that is
/// not occupied (a cost below kInscribedCost, or unknown).
core::Status check_goal_on_map(const core::Pose2& goal, const core::Grid<std::uint8_t>& map);

/// What became of one goal.
struct GoalDecision {
  std::uint64_t seq = 0;
  bool accepted = false;
  std::string reason;  ///< why rejected
  core::Pose2 goal{};
};

/// Goals from the operator port to the planning thread. Listener threads post() under a short
/// mutex that only the planning thread shares (never the control or costmap thread).
class GoalIntake {
 public:
  /// Any thread: a goal that passed the wire checks.
  void post(const comm::GoalSample& goal);
  /// Any thread: a goal that failed them (NaN, wrong robot id, seq 0).
  void post_rejected(std::uint64_t seq, std::string reason);

  /// Planning thread: checks each waiting goal against `map` and makes the newest acceptable
  /// one the node's mission (one go_to step). Returns every decision, in arrival order.
  std::vector<GoalDecision> apply(RobotNode& node, const core::Grid<std::uint8_t>& map);
  /// Planning thread: true when goals wait (so the caller fetches the map only then).
  bool pending() const;

 private:
  mutable std::mutex mutex_;
  std::vector<comm::GoalSample> goals_;
  std::vector<GoalDecision> rejected_;
};

/// The status message of a robot: RobotNode::status(), the control loop's faults and the last
/// goal decision. `stamp_ns` is CLOCK_REALTIME.
comm::RobotStatusSample make_status(const std::string& robot_id, const RobotStatus& status,
                                    const control::ControlOutputs& control,
                                    const std::optional<GoalDecision>& last_goal,
                                    std::int64_t stamp_ns);

/// Faults as the operator reads them ("" when none): the supervisor's stop reason when it
/// faulted, and the bus when it is off or TPDOs miss their deadline.
std::string faults_of(const control::ControlOutputs& control);

/// A wire scan as AMCL and the obstacle layers take it.
void to_laser_scan(const comm::ScanSample& in, localization::LaserScan& out);
/// A scan for the wire (a lidar driver, the simulator); `out`'s range buffer is reused.
void to_scan_sample(const localization::LaserScan& in, std::int64_t stamp_ns,
                    comm::ScanSample& out);

}  // namespace amr::robot
