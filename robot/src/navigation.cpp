#include <algorithm>
#include <cmath>
#include <utility>

#include "amr/robot/robot_node.hpp"

// The planning thread's mission: goto / dwell steps, global plans (with the start escape and
// the clear-costmap recovery), the region-entry guard, the DWA and the recovery supervisor.
namespace amr::robot {

namespace {

double distance(const core::Pose2& a, const core::Pose2& b) noexcept {
  return std::hypot(a.x - b.x, a.y - b.y);
}

}  // namespace

std::optional<core::Pose2> RobotNode::nearest_traversable(const core::Grid<std::uint8_t>& costs,
                                                          const core::Pose2& from,
                                                          double reach_m) const {
  const core::GridGeometry& g = costs.geometry();
  const auto centre = g.world_to_cell(from.position());
  if (!centre) {
    return std::nullopt;
  }
  const int r = static_cast<int>(std::ceil(reach_m / g.resolution_m));
  std::optional<core::Pose2> best;
  double best_d = reach_m;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const core::Cell c{centre->x + dx, centre->y + dy};
      if (!g.in_bounds(c) || costs.at(c) >= options_.config.planning.lethal_cost) {
        continue;
      }
      const core::Vec2 p = g.cell_center(c);
      const double d = std::hypot(p.x - from.x, p.y - from.y);
      if (d < best_d) {
        best_d = d;
        best = core::Pose2{p.x, p.y, from.yaw};
      }
    }
  }
  return best;
}

bool RobotNode::make_plan(const core::Pose2& from, const core::Pose2& goal) {
  const costmap::SnapshotHandle snapshot = global_.costmap->acquire();
  if (!snapshot || snapshot->version() == 0) {
    replan_result_ = planning::PlanStatus::invalid_input;
    return false;
  }
  planning::PlanRequest request;
  request.start = from;
  request.goal = goal;
  request.costs = &snapshot->costs();
  if (lanes_ && lanes_->geometry().same_as(snapshot->costs().geometry())) {
    request.lanes = &*lanes_;
  }
  request.regions = region_views_;
  {
    const FleetView view = fleet_view_.read();
    const double own =
        options_.config.costmap.robot_radius_m + options_.config.costmap.footprint_padding_m;
    for (std::size_t i = 0; i < view.count; ++i) {
      occupants_[i] = {view.robots[i].pose.position(), view.robots[i].radius_m + own};
    }
    request.occupants = {occupants_.data(), view.count};
  }
  plan_on_static_ = false;
  planning::PlanStatus status = planner_.plan(request, plan_);
  if (status == planning::PlanStatus::no_path) {
    // The robot may stand in an inscribed cell (pushed there by a recovery, or a fleet robot
    // came close): every edge out of it is blocked. Plan from the nearest traversable cell
    // within reach instead; the DWA drives out to the route from where the robot is.
    if (const auto escape = nearest_traversable(snapshot->costs(), from, 0.6)) {
      request.start = *escape;
      status = planner_.plan(request, plan_);
    }
  }
  goal_unreachable_ = status == planning::PlanStatus::goal_outside_map;
  if (status != planning::PlanStatus::ok && global_.layers.obstacle != nullptr) {
    // Clear-costmap recovery: lidar marks the robot cannot see again (another robot that
    // passed behind a wall) would block the route forever; real obstacles come back with the
    // next scan.
    global_.layers.obstacle->request_clear();
  }
  if (status == planning::PlanStatus::no_path || status == planning::PlanStatus::goal_blocked) {
    // Blocked for now, or for good? Judged on what cannot move: a route that exists on the
    // static map with keep-outs (and lanes) is only blocked by robots, a held region's
    // holder or a new obstacle, and the robot waits for it; one that does not exist fails.
    refresh_static(core::Nanoseconds{0});
    const costmap::SnapshotHandle fixed = static_.costmap->acquire();
    if (fixed && fixed->version() > 0) {
      planning::PlanRequest check = request;
      check.start = from;
      check.costs = &fixed->costs();
      planning::PlanStatus fixed_status = planner_.plan(check, static_plan_);
      if (fixed_status == planning::PlanStatus::no_path) {
        if (const auto escape = nearest_traversable(fixed->costs(), from, 0.6)) {
          check.start = *escape;
          fixed_status = planner_.plan(check, static_plan_);
        }
      }
      goal_unreachable_ = fixed_status == planning::PlanStatus::no_path ||
                          fixed_status == planning::PlanStatus::goal_blocked ||
                          fixed_status == planning::PlanStatus::goal_outside_map;
      if (fixed_status == planning::PlanStatus::ok && !static_plan_.poses.empty()) {
        // Only robots (or a new obstacle) are in the way: follow the static route up to them
        // rather than wait where the robot is. Standing in front of the one that blocks, it
        // is seen (an idle robot makes way, a mutual block is resolved); far off, it is not.
        plan_ = static_plan_;
        plan_on_static_ = true;
        status = planning::PlanStatus::ok;
        last_problem_ = "route to (" + std::to_string(goal.x) + ", " + std::to_string(goal.y) +
                        ") blocked by robots: following the static route up to them";
      }
    }
  }
  replan_result_ = status;
  if (status != planning::PlanStatus::ok) {
    last_problem_ = "no plan to (" + std::to_string(goal.x) + ", " + std::to_string(goal.y) +
                    "): " + std::string(planning::to_string(status));
    have_plan_ = false;
    return false;
  }
  guard_.set_plan(plan_, region_views_);
  plan_cursor_ = 0;
  have_plan_ = true;
  return true;
}

void RobotNode::refresh_static(core::Nanoseconds now) {
  if (static_dirty_) {
    static_dirty_ = false;
    static_.costmap->invalidate_master();
  }
  (void)static_.costmap->update(now);
}

void RobotNode::keep_regions_on_route() {
  // A grant is the right to pass through: while the next metres of the route still lead
  // into the region, stepping back out of its margin (a recovery back-up at the mouth) keeps
  // it, or the region goes to the next robot and the one that stood at the mouth blocks it.
  // A request or grant whose region the route no longer leads into is handed back
  // (RegionClientConfig::off_route_release). 6 m covers a wait point's way back to the route.
  constexpr double kAheadM = 6.0;
  const std::size_t n = plan_.poses.size();
  if (yield_ && !yield_->keep_region.empty()) {
    const std::lock_guard lock(client_mutex_);
    client_->keep_for_route(yield_->keep_region);
  }
  for (const core::Region& r : regions_) {
    double along = 0.0;
    for (std::size_t i = plan_cursor_; i < n && along <= kAheadM; ++i) {
      if (i > plan_cursor_) {
        along += core::distance(plan_.poses[i - 1].position(), plan_.poses[i].position());
      }
      if (r.in_inflation_region(plan_.poses[i].position())) {
        const std::lock_guard lock(client_mutex_);
        client_->keep_for_route(r.id);
        break;
      }
    }
  }
}

bool RobotNode::rear_blocked(const core::Grid<std::uint8_t>& costs, const core::Pose2& pose) {
  // The centre line behind the robot over the back-up distance (plus a cell): backing up is
  // blind for the DWA, so the recovery step is cut short before the footprint meets anything.
  const double reach = options_.config.planning.recovery.backup_distance_m + costs.resolution_m();
  rear_path_.clear();
  for (double d = costs.resolution_m(); d <= reach + 1e-9; d += costs.resolution_m()) {
    rear_path_.push_back(
        {pose.x - d * std::cos(pose.yaw), pose.y - d * std::sin(pose.yaw), pose.yaw});
  }
  if (planning::path_blocked(costs, rear_path_, 0, reach + 1.0,
                             options_.config.planning.lethal_cost)) {
    return true;
  }
  // Backing up travels against the heading: on a one-way lane that is driving against it.
  if (lanes_) {
    const core::LaneRule rule = costmap::lane_rule_of(options_.config.costmap);
    for (const core::Pose2& p : rear_path_) {
      if (const auto c = lanes_->geometry().world_to_cell(p.position())) {
        if (core::lane_pixel_cost(pose.yaw + core::kPi, lanes_->at(*c), rule) >=
            core::kLethalCost) {
          return true;
        }
      }
    }
  }
  // The centre line alone lets the body back into another robot: a fleet disc's ramp stays
  // below the inscribed cost right up to its edge. Check the body's disc at each sample.
  const core::GridGeometry& g = costs.geometry();
  const double radius =
      options_.config.costmap.robot_radius_m + options_.config.costmap.footprint_padding_m;
  const int r = static_cast<int>(std::ceil(radius / g.resolution_m));
  for (const core::Pose2& p : rear_path_) {
    const auto c = g.world_to_cell(p.position());
    if (!c) {
      return true;
    }
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) {
        const core::Cell q{c->x + dx, c->y + dy};
        if (dx * dx + dy * dy > r * r || !g.in_bounds(q)) {
          continue;
        }
        // Ahead of the robot's current body does not matter when backing up.
        const core::Vec2 w = g.cell_center(q);
        if ((w.x - pose.x) * std::cos(pose.yaw) + (w.y - pose.y) * std::sin(pose.yaw) > 0.0) {
          continue;
        }
        if (costs.at(q) == core::kLethalCost) {
          return true;
        }
      }
    }
  }
  return false;
}

void RobotNode::fail_step(core::Nanoseconds now, const planning::NavDecision& d) {
  if (idle_home_) {
    // Not a mission step: the way back to where the robot stood idle. It stays where it is.
    last_problem_ = "not back where it stood idle: " + std::string(planning::to_string(d.fail));
    end_idle_make_way(now);
    return;
  }
  ++failed_steps_;
  state_ = NodeState::failed;
  const MissionStep& step = mission_[step_];
  last_problem_ = "gave up on the goal (" + std::to_string(step.goal.x) + ", " +
                  std::to_string(step.goal.y) + "): " + std::string(planning::to_string(d.fail));
  next_step(now);
}

void RobotNode::next_step(core::Nanoseconds now) {
  yield_.reset();
  yield_requested_ = false;
  ++step_;
  step_started_ = false;
  have_plan_ = false;
  dwa_.reset();
  recovery_.reset();
  command(now, {});
}

void RobotNode::run_mission(core::Nanoseconds now, const core::Pose2& pose,
                            const core::Twist2& velocity) {
  const control::ControlOutputs out = controller_.outputs();
  note_fleet_motion(now);
  if (step_ >= mission_.size() && !idle_home_) {
    state_ = NodeState::idle;
    command(now, {});
    (void)idle_make_way(now, pose);
    return;
  }
  const bool can_drive = out.state == control::SafetyState::ready ||
                         out.state == control::SafetyState::driving ||
                         (out.state == control::SafetyState::stopping &&
                          out.reason == control::StopReason::stale_command);
  if (!can_drive) {
    state_ = NodeState::stopped;
    command(now, {});
    return;
  }
  // Idle and making way: a go-to back to where the robot stood, outside the mission.
  const MissionStep& step = idle_home_ ? idle_step_ : mission_[step_];
  if (step.kind == MissionStep::Kind::dwell) {
    if (!step_started_) {
      step_started_ = true;
      dwell_until_ = now + core::from_seconds(step.dwell_s);
    }
    state_ = NodeState::dwelling;
    command(now, {});
    if (now >= dwell_until_) {
      next_step(now);
    }
    return;
  }
  if (!step_started_) {
    step_started_ = true;
    was_held_back_ = false;
    have_plan_ = false;
    goal_unreachable_ = false;
    next_plan_try_ = now;
    const double timeout = options_.config.planning.goal_timeout_s;
    step_deadline_ = timeout > 0.0 ? now + core::from_seconds(timeout) : core::Nanoseconds{0};
    dwa_.reset();
    recovery_.reset();
  }
  const bool deadline_passed = step_deadline_.count() > 0 && now >= step_deadline_;
  const double time_s = core::to_seconds(now);
  // A plan to a stand-in for a blocked goal (another robot stands on it): plan again every
  // second, so the route reaches the real goal once it is free.
  if (have_plan_ && (plan_.goal_substituted || plan_on_static_) && now >= next_plan_try_) {
    have_plan_ = false;
  }
  if (yield_requested_ && !yield_) {
    start_yield(now, pose);
  }
  if (yield_ && yield_over(now, pose, step.goal)) {
    yield_.reset();  // the other robot has gone by: back to the real goal
    have_plan_ = false;
    next_plan_try_ = now;
    recovery_.reset();
  }
  if (!have_plan_ && now >= next_plan_try_) {
    if (!make_plan(pose, yield_ ? yield_->spot : step.goal)) {
      next_plan_try_ = now + core::from_seconds(1.0);
    } else if (plan_on_static_) {
      next_plan_try_ = now + core::from_seconds(2.0);
    } else if (plan_.goal_substituted) {
      next_plan_try_ = now + core::from_seconds(1.0);
      last_problem_ =
          "goal (" + std::to_string(step.goal.x) + ", " + std::to_string(step.goal.y) +
          ") is occupied: heading for the nearest free cell, planning again each second";
    }
  }
  if (!have_plan_) {
    planning::NavTick tick;
    tick.time_s = time_s;
    tick.pose = pose;
    tick.replan = std::exchange(replan_result_, std::nullopt);
    tick.goal_unreachable = goal_unreachable_;
    tick.deadline_passed = deadline_passed;
    tick.preferred_yaw = preferred_heading(pose);
    const planning::NavDecision d = recovery_.update(tick);
    if (d.state == planning::NavState::failed) {
      fail_step(now, d);
      return;
    }
    state_ = d.use_dwa ? NodeState::planning : waiting_state(now, d, pose);
    command(now, d.use_dwa ? core::Twist2{} : d.cmd);
    return;
  }

  // Where the robot is along the plan: the nearest pose a little ahead of the last one.
  const std::size_t n = plan_.poses.size();
  const std::size_t search_end = std::min(n, plan_cursor_ + 80);
  double best = distance(plan_.poses[plan_cursor_], pose);
  for (std::size_t i = plan_cursor_ + 1; i < search_end; ++i) {
    const double d = distance(plan_.poses[i], pose);
    if (d < best) {
      best = d;
      plan_cursor_ = i;
    }
  }

  keep_regions_on_route();
  const planning::RegionEntryDecision decision = guard_.update(
      pose, [this](std::size_t i) { return i < region_views_.size() && region_views_[i].held; });
  for (const auto& id : std::exchange(pending_region_requests_, {})) {
    const std::lock_guard lock(client_mutex_);
    send(client_->request(id, now));
  }
  if (decision.violation) {
    last_problem_ = "inside region " + std::string(decision.region_id) + " without its ticket";
  }
  waiting_for_ = decision.state == planning::RegionEntryState::clear
                     ? std::string()
                     : std::string(decision.region_id);
  const bool held_back = decision.state != planning::RegionEntryState::clear;
  if (was_held_back_ && !held_back) {
    // Granted: plan again from where the robot waited (a wait point can lie off the route),
    // so it enters through the middle of the region rather than cutting across its corner.
    was_held_back_ = false;
    have_plan_ = false;
    next_plan_try_ = now;
    command(now, {});
    return;
  }
  was_held_back_ = held_back;
  if (held_back && !yield_) {
    make_way_for_holder(now, pose, decision.region_id);
    if (yield_) {
      command(now, {});
      return;
    }
  }
  // An uncertain estimate (docs/localization.md "Health"): the true position may be metres
  // from the estimate, so a region the robot does not hold is kept 3 sigma further away than
  // the stop point, and the robot drives at half speed until the estimate is good again.
  const localization::LocalizationHealth health = localization_health();
  const bool uncertain = health.uncertain && health.sensor_updates > 0;
  if (uncertain && held_back) {
    const double sigma = std::sqrt(std::max(health.cov_xx, health.cov_yy));
    for (const core::Region& r : regions_) {
      if (r.id == decision.region_id &&
          r.hull.signed_distance(pose.position()) <
              r.margin_m + options_.config.planning.region_stop_distance_m + 3.0 * sigma) {
        state_ = NodeState::waiting_for_region;
        last_problem_ = "localization uncertain (sigma " + std::to_string(sigma) +
                        " m): holding before region " + r.id;
        command(now, {});
        return;
      }
    }
  }

  local_path_.clear();
  const std::size_t end = std::min(decision.path_end, n - 1);
  for (std::size_t i = plan_cursor_; i <= end && end >= plan_cursor_; ++i) {
    local_path_.push_back(plan_.poses[i]);
  }
  local_path_.push_back(decision.target);

  const costmap::SnapshotHandle snapshot = local_.costmap->acquire();
  if (!snapshot || snapshot->version() == 0) {
    command(now, {});
    return;
  }
  // The lane rule is applied by the DWA along each rollout's direction (the master prices
  // every lane cell from the current yaw, which would wall in a robot turned against its lane).
  const core::Grid<std::uint8_t>& local_costs = snapshot->heading_free_costs();
  planning::DwaInput input;
  input.pose = pose;
  input.velocity = velocity;
  input.costs = &local_costs;
  input.path = local_path_;
  if (lanes_) {
    input.lanes = &*lanes_;
    input.lane_rule = costmap::lane_rule_of(options_.config.costmap);
  }
  const planning::DwaResult result = dwa_.compute(input);
  last_dwa_ = result.status;

  planning::NavTick tick;
  tick.time_s = time_s;
  tick.pose = pose;
  tick.path_blocked = planning::path_blocked(local_costs, local_path_, 0,
                                             options_.config.planning.recovery.blocked_lookahead_m,
                                             options_.config.planning.lethal_cost);
  tick.dwa = result.status;
  tick.replan = std::exchange(replan_result_, std::nullopt);
  tick.rear_blocked = rear_blocked(local_costs, pose);
  if (yield_ && distance(pose, yield_->spot) < 0.4) {
    yield_->arrived = true;  // close enough to the passing place to hold there
  }
  const bool waiting = decision.state != planning::RegionEntryState::clear;
  // Standing before a region on purpose, at the stand-in of an occupied goal or in a passing
  // place: not stuck.
  tick.holding = (waiting && distance(pose, decision.target) < 0.5) ||
                 (plan_.goal_substituted && result.status == planning::DwaStatus::goal_reached) ||
                 (yield_ && yield_->arrived);
  tick.deadline_passed = deadline_passed;
  tick.preferred_yaw = preferred_heading(pose);
  const planning::NavDecision d = recovery_.update(tick);
  if (d.state == planning::NavState::failed) {
    fail_step(now, d);
    return;
  }
  if (d.stuck) {
    last_problem_ =
        "no progress for " +
        std::to_string(options_.config.planning.progress_checker.movement_time_allowance_s) +
        " s: " + planning::describe(result);
  }
  if (d.request_replan) {
    have_plan_ = false;
    next_plan_try_ = now;
    // The local half of the clear-costmap recovery: marks of a robot that passed through a
    // door the lidar sees only at a slant never clear, and block the path for ever. Real
    // obstacles are marked again by the next scan.
    if (local_.layers.obstacle != nullptr) {
      local_.layers.obstacle->request_clear();
    }
  }
  if (!d.use_dwa) {
    state_ = waiting_state(now, d, pose);
    command(now, d.cmd);
    return;
  }
  if (result.status == planning::DwaStatus::goal_reached) {
    command(now, result.cmd);
    if (yield_) {
      yield_->arrived = true;  // in the passing place: hold until the other robot is by
      state_ = NodeState::waiting_for_robot;
      waiting_for_ = yield_->other;
      return;
    }
    if (!waiting && idle_home_) {
      end_idle_make_way(now);  // back where it stood idle (or beside it, when that is taken)
      return;
    }
    if (!waiting && plan_.goal_substituted) {
      state_ = NodeState::planning;  // at the stand-in: the goal is still occupied
      return;
    }
    if (!waiting) {
      next_step(now);
      return;
    }
    state_ = NodeState::waiting_for_region;
    return;
  }
  state_ = waiting && decision.state == planning::RegionEntryState::waiting &&
                   distance(pose, decision.target) < 0.5
               ? NodeState::waiting_for_region
               : NodeState::driving;
  command(now, uncertain ? core::Twist2{0.5 * result.cmd.v, result.cmd.w} : result.cmd);
}

}  // namespace amr::robot
