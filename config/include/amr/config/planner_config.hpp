#pragma once

#include <string>

namespace amr::config {

class MapReader;

/// Global planner, region-entry behaviour and recovery (robot.yaml `planning:` section).
/// Cost names follow ROS global_planner / Nav2 NavFn so tunings carry over.
struct PlannerConfig {
  /// Cost of a step of one cell length through a free cell; the A* heuristic is this times the
  /// octile distance, so it stays admissible.
  double neutral_cost = 50.0;
  /// Added per unit of cell cost (0..252): edge = length * (neutral_cost + cost_factor * cost).
  double cost_factor = 3.0;
  /// Cells at or above this cost are not traversable (253 = inscribed, 254 = lethal).
  int lethal_cost = 253;
  /// Plan through unknown (255) cells, charged `unknown_cost`; false: unknown blocks.
  bool allow_unknown = true;
  int unknown_cost = 128;  ///< 0..252, charged for an unknown cell when allow_unknown
  /// Evaluate the lane rule (paper, Algorithm 1) for each edge's direction of travel.
  bool lane_aware = true;
  /// Shortcut the grid path where a straight segment crosses no higher cost.
  bool smooth_path = true;
  /// A region the robot does not hold: "stop" plans through it and marks a stop point before
  /// its inflation region; "avoid" treats its inflation region as lethal.
  std::string region_policy = "stop";
  /// The stop point keeps at least this distance [m] from the region's inflation region.
  double region_stop_distance_m = 0.3;
  /// Ask for the ticket once the robot is this close [m] to the stop point.
  double ticket_request_distance_m = 1.0;
  /// The robot counts as arrived at the stop point within this distance [m].
  double stop_tolerance_m = 0.15;
  /// A goal whose cell is blocked (another robot stands on it, the lidar sees something there)
  /// is planned to the traversable cell nearest to it within this distance [m] (as Nav2's
  /// planner `tolerance`); the robot plans again every second until the real goal is free,
  /// and waits at the stand-in meanwhile. 0: a blocked goal fails the plan.
  double goal_tolerance_m = 1.0;

  /// Per-goal deadline [s]: a goal not reached this long after its step started fails with
  /// "deadline passed". 0 = none: a route blocked by robots, a held region or a new obstacle
  /// is temporary, so the robot waits, backs off and re-plans for as long as it takes.
  double goal_timeout_s = 0.0;

  /// Nav2's SimpleProgressChecker: while following a plan, the robot must move
  /// `required_movement_radius_m` within `movement_time_allowance_s`, else recovery starts
  /// (a robot "driving" at 0.01 rad/s is stuck). Not while it waits on purpose (for a region,
  /// at the stand-in of an occupied goal).
  struct ProgressChecker {
    double required_movement_radius_m = 0.5;  ///< [m]
    double movement_time_allowance_s = 10.0;  ///< [s]
    bool operator==(const ProgressChecker&) const = default;
  } progress_checker;

  struct Recovery {
    /// Recovery steps (rotate, back up, wait, ...) tried without a plan the DWA can follow
    /// before the robot settles into waiting (wait, re-plan; a back-up now and then). The
    /// goal never fails from this; only an unreachable goal or goal_timeout_s fails it.
    int max_tries = 3;
    double rotate_angle_rad = 1.57;    ///< in-place rotation of the "rotate" step
    double rotate_speed_rad_s = 0.5;   ///< [rad/s]
    double backup_distance_m = 0.25;   ///< [m] straight back of the "back up" step
    double backup_speed_m_s = 0.1;     ///< [m/s]
    double wait_s = 3.0;               ///< [s] of the "wait" step
    double blocked_lookahead_m = 3.0;  ///< path ahead checked for newly blocked cells [m]
    bool operator==(const Recovery&) const = default;
  } recovery;
  bool operator==(const PlannerConfig&) const = default;
};

void read_section(MapReader& reader, PlannerConfig& config);

}  // namespace amr::config
