#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "amr/core/angles.hpp"
#include "amr/robot/robot_node.hpp"

// Waiting for other robots: who blocks the way, which way to face, and making way in a mutual
// block (a passing place). Planning thread.
namespace amr::robot {

std::string RobotNode::robot_blocking(const core::Pose2& pose) const {
  // The robot nearest to us whose disc comes within a body width of the path over the next
  // few metres: the one we wait for.
  const FleetView view = fleet_view_.read();
  const double reach = options_.config.planning.recovery.blocked_lookahead_m;
  const double own =
      options_.config.costmap.robot_radius_m + options_.config.costmap.footprint_padding_m;
  std::string best;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < view.count; ++i) {
    const FleetView::Entry& e = view.robots[i];
    const double d = std::hypot(e.pose.x - pose.x, e.pose.y - pose.y);
    if (d > reach + e.radius_m || d >= best_d) {
      continue;
    }
    bool near_path = local_path_.empty();
    for (const core::Pose2& p : local_path_) {
      if (std::hypot(p.x - e.pose.x, p.y - e.pose.y) <= e.radius_m + own) {
        near_path = true;
        break;
      }
    }
    if (near_path) {
      best_d = d;
      best.assign(e.id.data());
    }
  }
  return best;
}

std::optional<double> RobotNode::preferred_heading(const core::Pose2& pose) const {
  if (have_plan_ && !plan_.poses.empty()) {
    // The plan about a metre ahead of where the robot is along it.
    for (std::size_t i = plan_cursor_; i < plan_.poses.size(); ++i) {
      const core::Pose2& p = plan_.poses[i];
      if (std::hypot(p.x - pose.x, p.y - pose.y) >= 1.0) {
        return std::atan2(p.y - pose.y, p.x - pose.x);
      }
    }
    const core::Pose2& last = plan_.poses.back();
    if (std::hypot(last.x - pose.x, last.y - pose.y) > 0.1) {
      return std::atan2(last.y - pose.y, last.x - pose.x);
    }
  }
  if (lanes_) {
    if (const auto c = lanes_->geometry().world_to_cell(pose.position())) {
      const std::uint16_t pixel = lanes_->at(*c);
      if (pixel <= core::kMaxLanePixel) {
        return core::lane_pixel_to_rad(pixel);
      }
    }
  }
  return std::nullopt;
}

NodeState RobotNode::waiting_state(core::Nanoseconds now, const planning::NavDecision& d,
                                   const core::Pose2& pose) {
  if (d.state != planning::NavState::waiting) {
    return NodeState::recovering;
  }
  waiting_for_ = robot_blocking(pose);
  if (waiting_for_ != blocked_by_ || now - blocked_last_seen_ > core::from_seconds(1.0)) {
    blocked_by_ = waiting_for_;
    blocked_since_ = now;
  }
  blocked_last_seen_ = now;
  // Not at once: an idle robot in the way makes way by itself after a few seconds
  // (idle_make_way), and backing off from it would only take this robot out of its sight.
  if (!waiting_for_.empty() && !yield_ && now - blocked_since_ >= core::from_seconds(6.0)) {
    // Mutual blocking (the other robot stands still too, e.g. head-on in an aisle): one of
    // the two must make way, or both wait for ever. The one that yields is decided by a rule
    // both robots evaluate the same way.
    const FleetView view = fleet_view_.read();
    for (std::size_t i = 0; i < view.count; ++i) {
      const FleetView::Entry& e = view.robots[i];
      // The holder of a region never makes way for a robot queued for it: that robot makes
      // way (make_way_for_holder), and both backing off would leave the mouth empty for ever.
      if (waiting_for_ == e.id.data() && e.speed_m_s < 0.05 &&
          yields_to(options_.robot_id, waiting_for_) && !queued_for_my_region(waiting_for_)) {
        yield_requested_ = true;
      }
    }
  }
  return waiting_for_.empty() ? NodeState::waiting_for_route : NodeState::waiting_for_robot;
}

bool RobotNode::queued_for_my_region(const std::string& other) const {
  for (const traffic::RegionStatus& s : region_state_) {
    if (s.holder == options_.robot_id &&
        std::find(s.queue.begin(), s.queue.end(), other) != s.queue.end()) {
      return true;
    }
  }
  return false;
}

void RobotNode::make_way_for_holder(core::Nanoseconds now, const core::Pose2& pose,
                                    std::string_view region_id) {
  // Held back before a region whose holder has stopped close by: this robot most likely
  // stands where the holder has to pass, on its way in (the mouth of an aisle or corridor, the
  // way out of a wait point) or on its way out (in front of the mouth, where a robot waiting
  // on the axis kept the holder in the corridor's margin for 65 s in the generated suite's
  // corridor_6r_s4_wp). The holder cannot go round it and will not make way for it
  // (queued_for_my_region), so after a few seconds this robot steps aside, keeping its place
  // in the queue, and comes back once the holder has moved on (yield_over).
  std::string facing;
  const core::Region* region = nullptr;
  for (const core::Region& r : regions_) {
    region = r.id == region_id ? &r : region;
  }
  std::string_view holder;
  for (const traffic::RegionStatus& s : region_state_) {
    if (s.region_id == region_id && !s.holder_lost) {
      holder = s.holder;
    }
  }
  if (region != nullptr && !holder.empty() && holder != options_.robot_id) {
    const double own =
        options_.config.costmap.robot_radius_m + options_.config.costmap.footprint_padding_m;
    const double reach = options_.config.planning.recovery.blocked_lookahead_m + own + 0.5;
    const FleetView view = fleet_view_.read();
    for (std::size_t i = 0; i < view.count; ++i) {
      const FleetView::Entry& e = view.robots[i];
      // Outside the region it is on its way in, and may have to pass wherever this robot
      // stands. Inside (margin or polygon) it is on its way out only if it faces this robot
      // (within 45 degrees): a holder that stopped in a junction for a robot in another arm
      // is not kept in by this one, and making way for it there only churned the queue.
      const core::Vec2 to_me = pose.position() - e.pose.position();
      const double off_heading =
          std::abs(core::shortest_angular_distance(e.pose.yaw, std::atan2(to_me.y, to_me.x)));
      const bool in_its_way =
          !region->in_inflation_region(e.pose.position()) || off_heading <= 0.25 * core::kPi;
      if (holder == e.id.data() && e.speed_m_s < 0.05 && in_its_way &&
          core::distance(pose.position(), e.pose.position()) <= reach + e.radius_m) {
        facing.assign(e.id.data());
      }
    }
  }
  if (facing != holder_facing_) {
    holder_facing_ = facing;
    holder_facing_since_ = now;
    return;
  }
  if (facing.empty() || now - holder_facing_since_ < core::from_seconds(3.0)) {
    return;
  }
  holder_facing_since_ = now;  // no passing place now: look again in a few seconds
  waiting_for_ = facing;
  start_yield(now, pose);
  if (yield_) {
    yield_->keep_region.assign(region_id);
    last_problem_ += " (the holder of region " + std::string(region_id) + ")";
  }
}

bool RobotNode::yields_to(const std::string& me, const std::string& other) noexcept {
  // /multi_robot carries no priorities, so the robots agree on the id order: the larger id
  // makes way.
  return me > other;
}

void RobotNode::start_yield(core::Nanoseconds now, const core::Pose2& pose) {
  yield_requested_ = false;
  const FleetView view = fleet_view_.read();
  const FleetView::Entry* other = nullptr;
  for (std::size_t i = 0; i < view.count; ++i) {
    if (waiting_for_ == view.robots[i].id.data()) {
      other = &view.robots[i];
    }
  }
  const costmap::SnapshotHandle snapshot = global_.costmap->acquire();
  if (other == nullptr || !snapshot || snapshot->version() == 0) {
    return;
  }
  if (const auto spot = passing_place(snapshot->costs(), pose, *other)) {
    Yield y;
    y.spot = *spot;
    y.other = waiting_for_;
    y.other_pose = other->pose;
    y.since = now;
    yield_ = y;
    have_plan_ = false;
    next_plan_try_ = now;
    recovery_.reset();
    last_problem_ = "making way for " + y.other + ": passing place (" + std::to_string(spot->x) +
                    ", " + std::to_string(spot->y) + ")";
  }
}

bool RobotNode::yield_over(core::Nanoseconds now, const core::Pose2& pose,
                           const core::Pose2& goal) {
  if (now - yield_->since > core::from_seconds(60.0)) {
    return true;  // waited as long as a wait step cycle
  }
  for (const planning::RegionView& v : region_views_) {
    if (v.held && v.region != nullptr && v.region->id == yield_->keep_region) {
      return true;  // made way for the holder, and now the region is this robot's: go
    }
  }
  if (now < next_yield_check_) {
    return false;
  }
  next_yield_check_ = now + core::from_seconds(1.0);
  const FleetView view = fleet_view_.read();
  for (std::size_t i = 0; i < view.count; ++i) {
    const FleetView::Entry& e = view.robots[i];
    if (yield_->other == e.id.data()) {
      // It has moved on (a metre from where it stood), and the live route to the goal is open
      // again: it is by, not just following this robot out of the aisle. An idle robot goes
      // back to where it stood only once the other is clear of that too.
      const bool moved_on =
          core::distance(e.pose.position(), yield_->other_pose.position()) >= 1.0 &&
          (!idle_home_ || core::distance(e.pose.position(), idle_home_->position()) >=
                              2.0 + e.radius_m + options_.config.costmap.robot_radius_m);
      return moved_on && live_route_open(pose, goal);
    }
  }
  return true;  // gone from /multi_robot
}

bool RobotNode::live_route_open(const core::Pose2& from, const core::Pose2& goal) {
  const costmap::SnapshotHandle snapshot = global_.costmap->acquire();
  if (!snapshot || snapshot->version() == 0) {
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
  planning::PlanStatus status = planner_.plan(request, probe_plan_);
  if (status == planning::PlanStatus::no_path) {
    if (const auto escape = nearest_traversable(snapshot->costs(), from, 0.6)) {
      request.start = *escape;
      status = planner_.plan(request, probe_plan_);
    }
  }
  return status == planning::PlanStatus::ok;
}

void RobotNode::note_fleet_motion(core::Nanoseconds now) {
  const FleetView view = fleet_view_.read();
  for (std::size_t i = 0; i < view.count; ++i) {
    if (view.robots[i].speed_m_s >= 0.05) {
      last_moved_[view.robots[i].id.data()] = now;
    }
  }
}

bool RobotNode::idle_make_way(core::Nanoseconds now, const core::Pose2& pose) {
  const FleetView view = fleet_view_.read();
  const double own =
      options_.config.costmap.robot_radius_m + options_.config.costmap.footprint_padding_m;
  // A robot waiting for another stops about the blocked-path look-ahead short of it.
  const double reach = options_.config.planning.recovery.blocked_lookahead_m + own + 0.5;
  std::string waiting;
  for (std::size_t i = 0; i < view.count && waiting.empty(); ++i) {
    const FleetView::Entry& e = view.robots[i];
    const auto moved = last_moved_.find(e.id.data());
    // Came to a stop near us lately: waiting for us, or parked at its own goal beside us (then
    // making way once costs a minute). A robot that has stood there all along is not waiting
    // for us, and two idle robots never push each other about.
    if (e.speed_m_s >= 0.05 || moved == last_moved_.end() ||
        now - moved->second > core::from_seconds(20.0) ||
        std::hypot(pose.x - e.pose.x, pose.y - e.pose.y) > reach + e.radius_m) {
      continue;
    }
    waiting.assign(e.id.data());
  }
  if (waiting != idle_facing_) {
    idle_facing_ = waiting;
    idle_facing_since_ = now;
    return false;
  }
  // A few seconds: a robot that pauses on its way past is not waiting for us.
  if (waiting.empty() || now - idle_facing_since_ < core::from_seconds(3.0)) {
    return false;
  }
  idle_facing_since_ = now;  // no passing place now: look again in a few seconds
  last_moved_.erase(waiting);
  waiting_for_ = waiting;
  start_yield(now, pose);
  if (!yield_) {
    return false;
  }
  idle_home_ = pose;
  idle_step_ = MissionStep{MissionStep::Kind::go_to, pose, 0.0};
  step_started_ = false;
  state_ = NodeState::waiting_for_robot;
  return true;
}

void RobotNode::end_idle_make_way(core::Nanoseconds now) {
  idle_home_.reset();
  idle_facing_.clear();
  yield_.reset();
  yield_requested_ = false;
  step_started_ = false;
  have_plan_ = false;
  dwa_.reset();
  recovery_.reset();
  state_ = NodeState::idle;
  command(now, {});
}

bool RobotNode::open_around(const core::Grid<std::uint8_t>& costs, core::Cell c, int r) {
  const core::GridGeometry& g = costs.geometry();
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const core::Cell q{c.x + dx, c.y + dy};
      if (dx * dx + dy * dy <= r * r && (!g.in_bounds(q) || costs.at(q) != core::kFreeCost)) {
        return false;
      }
    }
  }
  return true;
}

std::optional<core::Pose2> RobotNode::passing_place(const core::Grid<std::uint8_t>& costs,
                                                    const core::Pose2& pose,
                                                    const FleetView::Entry& other) {
  // Breadth-first over traversable cells from the robot (the other robot's disc is lethal in
  // the global costmap, so the search runs away from it): the nearest comfortably free cell
  // a body width off the line through both robots (the aisle's axis) and clear of every
  // region. Bounded to 6 m; planning thread, allocates only the first time.
  const core::GridGeometry& g = costs.geometry();
  const auto start = g.world_to_cell(pose.position());
  if (!start) {
    return std::nullopt;
  }
  const double own =
      options_.config.costmap.robot_radius_m + options_.config.costmap.footprint_padding_m;
  const double off_axis = own + other.radius_m + 0.3;
  const core::Vec2 a = other.pose.position();
  const core::Vec2 b = pose.position();
  const double len = std::max(1e-6, core::distance(a, b));
  // The other robot will come along the line between the two, or along its own heading.
  const core::Vec2 dir{(b.x - a.x) / len, (b.y - a.y) / len};
  const core::Vec2 heading{std::cos(other.pose.yaw), std::sin(other.pose.yaw)};
  const auto reach = static_cast<int>(6.0 / g.resolution_m);
  // Room to turn round in the passing place: a spot tucked into the corner of an aisle mouth
  // is one the DWA cannot leave towards the aisle again.
  const auto clear_cells = static_cast<int>(std::ceil(own / g.resolution_m));
  const double keep_off = own + other.radius_m + 0.3;
  yield_seen_.assign(costs.size(), 0);
  yield_queue_.clear();
  yield_queue_.push_back(static_cast<std::uint32_t>(g.index(*start)));
  yield_seen_[g.index(*start)] = 1;
  for (std::size_t head = 0; head < yield_queue_.size(); ++head) {
    const core::Cell c = g.cell_of_index(yield_queue_[head]);
    const core::Vec2 p = g.cell_center(c);
    const core::Vec2 rel{p.x - a.x, p.y - a.y};
    const double across = std::min(std::abs(rel.x * dir.y - rel.y * dir.x),
                                   std::abs(rel.x * heading.y - rel.y * heading.x));
    bool in_region = false;
    for (const auto& r : regions_) {
      in_region = in_region || r.in_inflation_region(p);
    }
    if (across >= off_axis && core::distance(p, a) >= 1.0 && costs.at(c) == core::kFreeCost &&
        !in_region && open_around(costs, c, clear_cells)) {
      return core::Pose2{p.x, p.y, pose.yaw};
    }
    for (const core::Cell n : {core::Cell{c.x + 1, c.y}, core::Cell{c.x - 1, c.y},
                               core::Cell{c.x, c.y + 1}, core::Cell{c.x, c.y - 1}}) {
      if (!g.in_bounds(n) || std::abs(n.x - start->x) > reach || std::abs(n.y - start->y) > reach) {
        continue;
      }
      const std::size_t i = g.index(n);
      // Never squeeze past the other robot: making way on its side of it means meeting it
      // again in the mouth of the aisle.
      if (yield_seen_[i] != 0 || costs[i] >= options_.config.planning.lethal_cost ||
          core::distance(g.cell_center(n), a) < keep_off) {
        continue;
      }
      yield_seen_[i] = 1;
      yield_queue_.push_back(static_cast<std::uint32_t>(i));
    }
  }
  return std::nullopt;
}

}  // namespace amr::robot
