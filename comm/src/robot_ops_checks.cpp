#include <cmath>

#include "amr/comm/robot_ops.hpp"
#include "field_checks.hpp"

namespace amr::comm {

using checks::check_id;
using checks::finite_field;
using checks::invalid;
using checks::number;

core::Status check_goal(const GoalSample& g) {
  if (auto ok = check_id(g.robot_id, "goal.robot_id"); !ok) {
    return ok;
  }
  if (g.seq == 0) {
    return invalid("goal.seq: expected > 0, got 0");
  }
  for (const auto& [v, field] : {std::pair{g.goal.x, "goal.x_m"}, std::pair{g.goal.y, "goal.y_m"},
                                 std::pair{g.goal.yaw, "goal.yaw_rad"}}) {
    if (auto ok = finite_field(v, field); !ok) {
      return ok;
    }
  }
  return {};
}

core::Status check_status(const RobotStatusSample& s) {
  if (auto ok = check_id(s.robot_id, "status.robot_id"); !ok) {
    return ok;
  }
  if (!core::is_finite(s.pose) || !core::is_finite(s.velocity)) {
    return invalid("status: non-finite pose or velocity from " + s.robot_id);
  }
  if (!std::isfinite(s.loc_std_xy_m) || !std::isfinite(s.loc_std_yaw_rad) ||
      !(s.loc_explained >= 0.0 && s.loc_explained <= 1.0)) {
    return invalid(
        "status.loc_std_xy_m / loc_std_yaw_rad / loc_explained: expected finite "
        "numbers, loc_explained in [0, 1], from " +
        s.robot_id);
  }
  return {};
}

core::Status check_scan(const ScanSample& s) {
  if (!std::isfinite(s.angle_min_rad) || !std::isfinite(s.angle_increment_rad)) {
    return invalid("scan.angle_min_rad / angle_increment_rad: expected finite numbers");
  }
  if (!(s.range_min_m >= 0.0F) || !(s.range_max_m > s.range_min_m) ||
      !std::isfinite(s.range_max_m)) {
    return invalid("scan.range_max_m: expected finite and > range_min_m >= 0, got [" +
                   number(s.range_min_m) + ", " + number(s.range_max_m) + "]");
  }
  if (!core::is_finite(s.sensor_pose)) {
    return invalid("scan.sensor_x_m / sensor_y_m / sensor_yaw_rad: expected finite numbers");
  }
  if (s.ranges_m.empty() || s.ranges_m.size() > kMaxScanBeams) {
    return invalid("scan.ranges_m: expected 1.." + std::to_string(kMaxScanBeams) + " beams, got " +
                   std::to_string(s.ranges_m.size()));
  }
  return {};
}

core::Status check_plan(const PlanSample& p) {
  if (auto ok = check_id(p.robot_id, "plan.robot_id"); !ok) {
    return ok;
  }
  if (p.poses.size() > kMaxPlanPoses) {
    return invalid("plan.poses: " + std::to_string(p.poses.size()) + " poses, at most " +
                   std::to_string(kMaxPlanPoses));
  }
  for (const auto& pose : p.poses) {
    if (!core::is_finite(pose)) {
      return invalid("plan.poses: expected finite x, y, yaw in every pose, from " + p.robot_id);
    }
  }
  return {};
}

}  // namespace amr::comm
