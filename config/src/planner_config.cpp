#include "amr/config/planner_config.hpp"

#include "amr/config/yaml_reader.hpp"

namespace amr::config {

void read_section(MapReader& r, PlannerConfig& c) {
  const Check positive = greater_than(0.0);
  const Check non_negative = at_least(0.0);
  r.field("neutral_cost", c.neutral_cost, positive)
      .field("cost_factor", c.cost_factor, non_negative)
      .field("lethal_cost", c.lethal_cost, in_range(1, 255))
      .field("allow_unknown", c.allow_unknown)
      .field("unknown_cost", c.unknown_cost, in_range(0, 252))
      .field("lane_aware", c.lane_aware)
      .field("smooth_path", c.smooth_path)
      .field("region_policy", c.region_policy, one_of({"stop", "avoid"}))
      .field("region_stop_distance_m", c.region_stop_distance_m, non_negative)
      .field("ticket_request_distance_m", c.ticket_request_distance_m, non_negative)
      .field("stop_tolerance_m", c.stop_tolerance_m, positive)
      .field("goal_tolerance_m", c.goal_tolerance_m, non_negative);
  r.field("goal_timeout_s", c.goal_timeout_s, non_negative);
  auto progress = r.section("progress_checker");
  progress
      .field("required_movement_radius_m", c.progress_checker.required_movement_radius_m, positive)
      .field("movement_time_allowance_s", c.progress_checker.movement_time_allowance_s, positive);
  progress.finish();
  auto rec = r.section("recovery");
  rec.field("max_tries", c.recovery.max_tries, in_range(0, 100))
      .field("rotate_angle_rad", c.recovery.rotate_angle_rad, non_negative)
      .field("rotate_speed_rad_s", c.recovery.rotate_speed_rad_s, positive)
      .field("backup_distance_m", c.recovery.backup_distance_m, non_negative)
      .field("backup_speed_m_s", c.recovery.backup_speed_m_s, positive)
      .field("wait_s", c.recovery.wait_s, non_negative)
      .field("blocked_lookahead_m", c.recovery.blocked_lookahead_m, positive);
  rec.finish();
  r.finish();
}

}  // namespace amr::config
