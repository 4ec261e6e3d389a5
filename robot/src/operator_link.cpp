#include "amr/robot/operator_link.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "amr/core/cost_values.hpp"

namespace amr::robot {

core::Status check_goal_on_map(const core::Pose2& goal, const core::Grid<std::uint8_t>& map) {
  if (!core::is_finite(goal)) {
    return core::make_error(core::ErrorCode::invalid_argument, "goal: expected finite x, y, yaw");
  }
  const auto cell = map.geometry().world_to_cell(goal.position());
  if (!cell) {
    const auto& g = map.geometry();
    std::ostringstream o;
    o << "goal (" << goal.x << ", " << goal.y << "): outside the map (" << g.width << " x "
      << g.height << " cells of " << g.resolution_m << " m from origin (" << g.origin.x << ", "
      << g.origin.y << "))";
    return core::make_error(core::ErrorCode::out_of_range, o.str());
  }
  const std::uint8_t cost = map.at(*cell);
  if (cost >= core::kInscribedCost && cost != core::kUnknownCost) {
    std::ostringstream o;
    o << "goal (" << goal.x << ", " << goal.y << "): on an occupied map cell (cost "
      << static_cast<int>(cost) << ", expected < " << static_cast<int>(core::kInscribedCost) << ")";
    return core::make_error(core::ErrorCode::invalid_argument, o.str());
  }
  return {};
}

void GoalIntake::post(const comm::GoalSample& goal) {
  const std::lock_guard lock(mutex_);
  goals_.push_back(goal);
}

void GoalIntake::post_rejected(std::uint64_t seq, std::string reason) {
  const std::lock_guard lock(mutex_);
  rejected_.push_back({seq, false, std::move(reason), {}});
}

bool GoalIntake::pending() const {
  const std::lock_guard lock(mutex_);
  return !goals_.empty() || !rejected_.empty();
}

std::vector<GoalDecision> GoalIntake::apply(RobotNode& node, const core::Grid<std::uint8_t>& map) {
  std::vector<comm::GoalSample> goals;
  std::vector<GoalDecision> decisions;
  {
    const std::lock_guard lock(mutex_);
    goals.swap(goals_);
    decisions.swap(rejected_);
  }
  std::optional<core::Pose2> newest;
  for (const auto& g : goals) {
    GoalDecision d;
    d.seq = g.seq;
    d.goal = g.goal;
    if (auto ok = check_goal_on_map(g.goal, map); !ok) {
      d.reason = ok.error().message;
    } else {
      d.accepted = true;
      newest = g.goal;
    }
    decisions.push_back(std::move(d));
  }
  if (newest) {
    node.set_mission({MissionStep{MissionStep::Kind::go_to, *newest, 0.0}});
  }
  return decisions;
}

std::string faults_of(const control::ControlOutputs& c) {
  std::string out;
  if (c.state == control::SafetyState::fault) {
    out = std::string(control::to_string(c.reason));
  }
  using firmware_if::CycleStatus;
  if (c.bus == CycleStatus::bus_off || c.bus == CycleStatus::degraded) {
    out += (out.empty() ? "bus " : ", bus ") + std::string(firmware_if::to_string(c.bus));
  }
  return out;
}

comm::RobotStatusSample make_status(const std::string& robot_id, const RobotStatus& s,
                                    const control::ControlOutputs& control,
                                    const std::optional<GoalDecision>& last_goal,
                                    std::int64_t stamp_ns) {
  comm::RobotStatusSample m;
  m.robot_id = robot_id;
  m.stamp_ns = stamp_ns;
  m.state = std::string(to_string(s.state));
  m.pose = s.pose;
  m.velocity = s.velocity;
  m.localized = s.localized;
  m.step = static_cast<std::uint32_t>(s.step);
  m.steps = static_cast<std::uint32_t>(s.steps);
  m.mission_done = s.mission_done;
  m.failed_steps = static_cast<std::uint32_t>(s.failed_steps);
  m.waiting_for = s.waiting_for;
  m.safety = std::string(control::to_string(s.safety));
  m.stop_reason = std::string(control::to_string(s.stop_reason));
  m.faults = faults_of(control);
  m.last_problem = s.last_problem;
  const localization::LocalizationHealth& h = s.localization;
  m.loc_uncertain = h.uncertain;
  m.loc_std_xy_m = std::sqrt(std::max({h.cov_xx, h.cov_yy, 0.0}));
  m.loc_std_yaw_rad = std::sqrt(std::max(h.cov_yaw, 0.0));
  m.loc_explained = std::clamp(h.explained_fraction, 0.0, 1.0);
  m.loc_beams_excluded_fleet = static_cast<std::uint32_t>(h.beams_excluded_fleet);
  if (last_goal) {
    m.goal_seq = last_goal->seq;
    m.goal_result = last_goal->accepted ? "accepted" : "rejected";
    m.goal_reason = last_goal->reason;
  }
  return m;
}

void to_laser_scan(const comm::ScanSample& in, localization::LaserScan& out) {
  out.ranges.assign(in.ranges_m.begin(), in.ranges_m.end());
  out.angle_min = in.angle_min_rad;
  out.angle_increment = in.angle_increment_rad;
  out.range_min = in.range_min_m;
  out.range_max = in.range_max_m;
  out.sensor_pose = in.sensor_pose;
}

void to_scan_sample(const localization::LaserScan& in, std::int64_t stamp_ns,
                    comm::ScanSample& out) {
  out.stamp_ns = stamp_ns;
  out.ranges_m.resize(in.ranges.size());
  for (std::size_t i = 0; i < in.ranges.size(); ++i) {
    out.ranges_m[i] = static_cast<float>(in.ranges[i]);
  }
  out.angle_min_rad = static_cast<float>(in.angle_min);
  out.angle_increment_rad = static_cast<float>(in.angle_increment);
  out.range_min_m = static_cast<float>(in.range_min);
  out.range_max_m = static_cast<float>(in.range_max);
  out.sensor_pose = in.sensor_pose;
}

}  // namespace amr::robot
