#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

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

NodeState RobotNode::waiting_state(const planning::NavDecision& d, const core::Pose2& pose) {
  if (d.state != planning::NavState::waiting) {
    return NodeState::recovering;
  }
  waiting_for_ = robot_blocking(pose);
  if (!waiting_for_.empty() && !yield_) {
    // Mutual blocking (the other robot stands still too, e.g. head-on in an aisle): one of
    // the two must make way, or both wait for ever. The one that yields is decided by a rule
    // both robots evaluate the same way.
    const FleetView view = fleet_view_.read();
    for (std::size_t i = 0; i < view.count; ++i) {
      const FleetView::Entry& e = view.robots[i];
      if (waiting_for_ == e.id.data() && e.speed_m_s < 0.05 &&
          yields_to(options_.robot_id, waiting_for_)) {
        yield_requested_ = true;
      }
    }
  }
  return waiting_for_.empty() ? NodeState::waiting_for_route : NodeState::waiting_for_robot;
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

bool RobotNode::yield_over(core::Nanoseconds now) const {
  const FleetView view = fleet_view_.read();
  for (std::size_t i = 0; i < view.count; ++i) {
    const FleetView::Entry& e = view.robots[i];
    if (yield_->other == e.id.data()) {
      // It moved on (a metre from where it stood), or waited as long as a wait step cycle.
      return core::distance(e.pose.position(), yield_->other_pose.position()) >= 1.0 ||
             now - yield_->since > core::from_seconds(60.0);
    }
  }
  return true;  // gone from /multi_robot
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
        !in_region) {
      return core::Pose2{p.x, p.y, pose.yaw};
    }
    for (const core::Cell n : {core::Cell{c.x + 1, c.y}, core::Cell{c.x - 1, c.y},
                               core::Cell{c.x, c.y + 1}, core::Cell{c.x, c.y - 1}}) {
      if (!g.in_bounds(n) || std::abs(n.x - start->x) > reach || std::abs(n.y - start->y) > reach) {
        continue;
      }
      const std::size_t i = g.index(n);
      if (yield_seen_[i] != 0 || costs[i] >= options_.config.planning.lethal_cost) {
        continue;
      }
      yield_seen_[i] = 1;
      yield_queue_.push_back(static_cast<std::uint32_t>(i));
    }
  }
  return std::nullopt;
}

}  // namespace amr::robot
