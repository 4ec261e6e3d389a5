#pragma once

#include <string>
#include <vector>

namespace amr::config {

class MapReader;

/// Layered costmap: which layers, in which order, and each layer's parameters.
struct CostmapConfig {
  /// Enabled layers in composition order (static, obstacle, inflation, prohibition, lane,
  /// fleet, region).
  std::vector<std::string> layers{"static", "obstacle", "inflation", "prohibition",
                                  "lane",   "fleet",    "region"};
  double robot_radius_m = 0.3;  ///< circular footprint [m]
  /// [m] added to the footprint the robot plans with and announces to the fleet (Nav2's
  /// footprint_padding): two robots keep at least twice this apart, and a cell-sized
  /// discretisation error never turns into contact.
  double footprint_padding_m = 0.05;
  double local_width_m = 10.0;        ///< rolling window [m]
  double local_height_m = 10.0;       ///< [m]
  double local_resolution_m = 0.05;   ///< [m / cell]
  double max_compose_rate_hz = 50.0;  ///< event-driven composition is capped at this rate
  double tick_rate_hz = 10.0;         ///< composition without input (stale poses, sensors)
  /// SCHED_FIFO priority of amrd's local costmap thread where permitted; 0 = SCHED_OTHER.
  /// When set, below control.rt_priority: a composition must never delay a control cycle.
  int rt_priority = 0;
  bool track_unknown = true;  ///< keep 255 for unknown cells instead of free

  struct Obstacle {
    double max_obstacle_range_m = 2.5;  ///< hits farther away are not marked
    double raytrace_max_range_m = 3.0;  ///< beams clear free space up to this range
    bool operator==(const Obstacle&) const = default;
  } obstacle;

  struct Inflation {
    double inflation_radius_m = 0.55;
    double cost_scaling_factor = 3.0;
    bool operator==(const Inflation&) const = default;
  } inflation;

  struct Prohibition {
    int cost = 254;  ///< 254 forbids; lower lets a robot cross to escape ("non-maximum level")
    bool operator==(const Prohibition&) const = default;
  } prohibition;

  struct Lane {
    double forward_cos = 0.4;    ///< cos(yaw - lane) >= this: with the lane
    double backward_cos = -0.4;  ///< cos(yaw - lane) <= this: against the lane
    int cost_with = 0;
    int cost_across = 128;
    int cost_against = 254;
    double yaw_step_rad = 0.05;  ///< recompute when the yaw changed by more than this
    bool operator==(const Lane&) const = default;
  } lane;

  struct Fleet {
    double stale_timeout_s = 1.0;     ///< poses older than this [s] start to fade out
    double fade_s = 1.0;              ///< [s] costs decrease to 0 over this, then removed
    double inflation_radius_m = 0.6;  ///< bell-shaped cost around each robot's disc
    double cost_scaling_factor = 5.0;
    bool operator==(const Fleet&) const = default;
  } fleet;
  bool operator==(const CostmapConfig&) const = default;
};

void read_section(MapReader& reader, CostmapConfig& config);

}  // namespace amr::config
