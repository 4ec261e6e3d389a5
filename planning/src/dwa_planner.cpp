#include "amr/planning/dwa_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "amr/core/angles.hpp"
#include "amr/core/cost_values.hpp"

namespace amr::planning {

namespace {

constexpr std::uint16_t kUnreachable = std::numeric_limits<std::uint16_t>::max();

int sign_of(double v, double dead_band) noexcept {
  return v > dead_band ? 1 : (v < -dead_band ? -1 : 0);
}

double sample_at(const VelocityRange& range, int samples, int i, double single) noexcept {
  if (samples <= 1 || range.hi - range.lo < 1e-12) {
    return single;
  }
  return range.lo +
         (range.hi - range.lo) * static_cast<double>(i) / static_cast<double>(samples - 1);
}

constexpr double kTrappedDistanceM = 100.0;  // [m] distance terms of a rollout ending trapped

bool traversable(std::uint8_t cost) noexcept {
  return cost < core::kInscribedCost;
}

}  // namespace

DwaPlanner::DwaPlanner(const config::DwaConfig& params, double robot_radius_m)
    : params_(params), robot_radius_m_(robot_radius_m) {}

void DwaPlanner::set_params(const config::DwaConfig& params) noexcept {
  params_ = params;
}

void DwaPlanner::reset() noexcept {
  v_sign_ = 0;
  w_sign_ = 0;
  flip_active_ = false;
  latched_ = false;
  turn_to_.reset();
  prefer_translation_cycles_ = 0;
}

AxisLimits DwaPlanner::linear_limits() const noexcept {
  return {params_.min_vel_x, params_.max_vel_x, params_.acc_lim_x, params_.decel_lim_x};
}

AxisLimits DwaPlanner::angular_limits() const noexcept {
  return {-params_.max_vel_theta, params_.max_vel_theta, params_.acc_lim_theta,
          params_.decel_lim_theta};
}

void DwaPlanner::prepare_footprint(double resolution_m) {
  if (resolution_m == footprint_resolution_m_) {
    return;
  }
  footprint_resolution_m_ = resolution_m;
  ring_.clear();
  const double r_cells = robot_radius_m_ / resolution_m;
  const int steps = std::max(16, static_cast<int>(std::ceil(core::kTwoPi * r_cells * 2.0)));
  for (int i = 0; i < steps; ++i) {
    const double a = core::kTwoPi * static_cast<double>(i) / static_cast<double>(steps);
    const core::Cell c{static_cast<int>(std::lround(r_cells * std::cos(a))),
                       static_cast<int>(std::lround(r_cells * std::sin(a)))};
    if (std::find(ring_.begin(), ring_.end(), c) == ring_.end() && !(c == core::Cell{0, 0})) {
      ring_.push_back(c);
    }
  }
}

int DwaPlanner::footprint_cost(const core::Grid<std::uint8_t>& costs, core::Cell c) const noexcept {
  const core::GridGeometry& geo = costs.geometry();
  int worst = costs.at(c);
  for (const core::Cell off : ring_) {
    const core::Cell p{c.x + off.x, c.y + off.y};
    if (!geo.in_bounds(p)) {
      continue;
    }
    const int cost = costs.at(p);
    if (cost == core::kUnknownCost) {
      continue;  // unknown around the robot is the sensor's blind spot, not an obstacle
    }
    worst = std::max(worst, cost);
  }
  return worst;
}

int DwaPlanner::ring_lethal_count(const core::Grid<std::uint8_t>& costs,
                                  core::Cell c) const noexcept {
  const core::GridGeometry& geo = costs.geometry();
  int n = 0;
  for (const core::Cell off : ring_) {
    const core::Cell p{c.x + off.x, c.y + off.y};
    if (geo.in_bounds(p) && costs.at(p) == core::kLethalCost) {
      ++n;
    }
  }
  return n;
}

int DwaPlanner::cached_footprint_cost(const core::Grid<std::uint8_t>& costs,
                                      core::Cell c) const noexcept {
  const std::size_t i = costs.geometry().index(c);
  if (footprint_stamp_[i] != cycle_) {
    footprint_stamp_[i] = cycle_;
    footprint_memo_[i] = static_cast<std::uint8_t>(footprint_cost(costs, c));
  }
  return footprint_memo_[i];
}

void DwaPlanner::wavefront(const core::Grid<std::uint8_t>& costs, std::vector<std::uint16_t>& dist,
                           std::size_t seeds) {
  const int width = costs.width();
  const int height = costs.height();
  std::size_t head = 0;
  std::size_t tail = seeds;
  while (head < tail) {
    const std::uint32_t i = queue_[head++];
    const int x = static_cast<int>(i % static_cast<std::uint32_t>(width));
    const int y = static_cast<int>(i / static_cast<std::uint32_t>(width));
    const auto next = static_cast<std::uint16_t>(dist[i] + 1);
    const auto visit = [&](int nx, int ny) {
      if (nx < 0 || ny < 0 || nx >= width || ny >= height) {
        return;
      }
      const auto n = static_cast<std::uint32_t>(ny * width + nx);
      if (dist[n] != kUnreachable || !traversable(costs[n])) {
        return;
      }
      dist[n] = next;
      queue_[tail++] = n;
    };
    visit(x + 1, y);
    visit(x - 1, y);
    visit(x, y + 1);
    visit(x, y - 1);
  }
}

void DwaPlanner::prepare_maps(const DwaInput& input, std::size_t first, std::size_t local_goal) {
  const core::Grid<std::uint8_t>& costs = *input.costs;
  const core::GridGeometry& geo = costs.geometry();
  if (path_dist_.size() != costs.size()) {
    path_dist_.assign(costs.size(), kUnreachable);
    goal_dist_.assign(costs.size(), kUnreachable);
    queue_.assign(costs.size(), 0);
  }
  std::fill(path_dist_.begin(), path_dist_.end(), kUnreachable);
  std::fill(goal_dist_.begin(), goal_dist_.end(), kUnreachable);

  // Path cells: each pose, and points in between where poses are more than a cell apart.
  std::size_t seeds = 0;
  const auto seed_path = [&](core::Vec2 p) {
    const auto c = geo.world_to_cell(p);
    if (!c) {
      return;
    }
    const auto i = static_cast<std::uint32_t>(geo.index(*c));
    if (path_dist_[i] == 0 || !traversable(costs[i])) {
      return;
    }
    path_dist_[i] = 0;
    queue_[seeds++] = i;
  };
  for (std::size_t k = first; k <= local_goal; ++k) {
    const core::Vec2 p = input.path[k].position();
    if (k > first) {
      const core::Vec2 q = input.path[k - 1].position();
      const double gap = core::distance(p, q);
      const int n = static_cast<int>(std::ceil(gap / (0.5 * geo.resolution_m)));
      for (int s = 1; s < n; ++s) {
        const double t = static_cast<double>(s) / static_cast<double>(n);
        seed_path(q + t * (p - q));
      }
    }
    seed_path(p);
  }
  wavefront(costs, path_dist_, seeds);

  const core::Cell goal_cell = *geo.world_to_cell(input.path[local_goal].position());
  const auto g = static_cast<std::uint32_t>(geo.index(goal_cell));
  goal_dist_[g] = 0;
  queue_[0] = g;
  wavefront(costs, goal_dist_, 1);
}

double DwaPlanner::oscillation_term(Sample s) const noexcept {
  if (!flip_active_) {
    return 0.0;
  }
  const double stopped = params_.trans_stopped_velocity;
  const int sv = sign_of(s.v, stopped);
  if (sv != 0 && v_sign_ != 0 && sv != v_sign_) {
    return 1.0;
  }
  if (sv == 0) {
    const int sw = sign_of(s.w, 1e-6);
    if (sw != 0 && w_sign_ != 0 && sw != w_sign_) {
      return 1.0;
    }
  }
  return 0.0;
}

void DwaPlanner::remember_motion(const core::Pose2& pose, Sample chosen) noexcept {
  if (flip_active_ &&
      (core::distance(pose.position(), flip_pose_.position()) >= params_.oscillation_reset_dist ||
       std::abs(core::shortest_angular_distance(flip_pose_.yaw, pose.yaw)) >=
           params_.oscillation_reset_angle)) {
    flip_active_ = false;
  }
  const int sv = sign_of(chosen.v, params_.trans_stopped_velocity);
  const int sw = sign_of(chosen.w, 1e-6);
  bool flipped = false;
  if (sv != 0) {
    flipped = v_sign_ != 0 && sv != v_sign_;
    v_sign_ = sv;
  } else if (sw != 0) {
    flipped = w_sign_ != 0 && sw != w_sign_;
    w_sign_ = sw;
  }
  if (flipped) {
    flip_active_ = true;
    flip_pose_ = pose;
  }
}

bool DwaPlanner::score(const DwaInput& input, Sample s, bool near_goal, bool align,
                       const core::Pose2& goal, DwaResult& result, double& total,
                       CriticTerms& terms) const {
  const auto reject = [&](Rejection r) {
    ++result.rejected[static_cast<std::size_t>(r)];
    return false;
  };
  const config::DwaConfig& p = params_;
  if (std::abs(s.v) < p.trans_stopped_velocity &&
      (std::abs(s.w) < p.min_speed_theta || std::abs(s.w) < 1e-6)) {
    return reject(Rejection::not_moving);
  }
  const core::Grid<std::uint8_t>& costs = *input.costs;
  const core::GridGeometry& geo = costs.geometry();
  const double horizon = p.sim_time;
  const auto steps = static_cast<int>(
      std::max(1.0, std::ceil(std::max(std::abs(s.v) * horizon / p.sim_granularity,
                                       std::abs(s.w) * horizon / p.angular_sim_granularity))));
  const double dt = horizon / static_cast<double>(steps);
  // Simulate in the grid frame, in cell units: no world <-> grid transform per step.
  const core::Vec2 start = geo.world_to_grid(input.pose.position());
  const double inv_res = 1.0 / geo.resolution_m;
  const double step = s.v * dt * inv_res;  // [cells] per step
  double x = start.x;
  double y = start.y;
  double c = std::cos(input.pose.yaw - geo.origin.yaw);
  double sn = std::sin(input.pose.yaw - geo.origin.yaw);
  const double dc = std::cos(s.w * dt);
  const double ds = std::sin(s.w * dt);
  terms = CriticTerms{};
  core::Cell last{-1, -1};
  core::Cell cell{};
  const core::Grid<std::uint16_t>* lanes = input.lanes;
  const core::Cell start_cell{static_cast<int>(std::floor(start.x)),
                              static_cast<int>(std::floor(start.y))};
  const int start_centre = geo.in_bounds(start_cell) ? costs.at(start_cell) : 0;
  const bool start_trapped = trapped_;
  const bool moving = std::abs(s.v) > 1e-9;  // any translation travels somewhere
  for (int k = 0; k < steps; ++k) {
    x += step * c;
    y += step * sn;
    const double c2 = c * dc - sn * ds;
    sn = sn * dc + c * ds;
    c = c2;
    cell = {static_cast<int>(std::floor(x)), static_cast<int>(std::floor(y))};
    if (cell == last) {
      continue;  // a circular footprint costs the same wherever its centre cell is the same
    }
    last = cell;
    if (!geo.in_bounds(cell)) {
      return reject(Rejection::off_map);
    }
    const int centre = costs.at(cell);
    if (centre == core::kUnknownCost) {
      return reject(Rejection::unknown);
    }
    const int footprint = cached_footprint_cost(costs, cell);
    // Escape: a robot already too close to something (pushed by a recovery, a robot that came
    // near) may move within its own footprint as long as it gets no closer; anything else
    // would reject every trajectory and leave it standing there.
    // Costs saturate near obstacles (inscribed band, a fleet disc's plateau), so "no closer"
    // is judged by the lethal cells under the footprint's ring: never more than at the start.
    const bool escaping =
        start_trapped && centre <= start_centre && centre < core::kLethalCost &&
        geo.resolution_m * std::hypot(x - start.x, y - start.y) <= robot_radius_m_ &&
        (x - start.x) * away_.x + (y - start.y) * away_.y >= 0.0 &&
        ring_lethal_count(costs, cell) <= trapped_lethal_;
    if (!escaping && (centre >= core::kInscribedCost || footprint >= core::kLethalCost)) {
      return reject(Rejection::collision);
    }
    terms.obstacle =
        std::max(terms.obstacle,
                 static_cast<double>(std::min(footprint, static_cast<int>(core::kInscribedCost))));
    if (lanes != nullptr && moving) {
      const core::Vec2 world = geo.cell_center(cell);
      const auto lc = lanes->geometry().world_to_cell(world);
      if (lc) {
        // Direction of travel of this step: the heading, or its opposite when reversing.
        const double heading = std::atan2(sn, c) + geo.origin.yaw + (s.v < 0.0 ? core::kPi : 0.0);
        const std::uint8_t lane_cost =
            core::lane_pixel_cost(heading, lanes->at(*lc), input.lane_rule);
        if (lane_cost >= core::kLethalCost) {
          return reject(Rejection::against_lane);
        }
        terms.lane = std::max(terms.lane,
                              static_cast<double>(std::min<int>(lane_cost, core::kLethalCost - 1)));
      }
    }
  }
  terms.obstacle = std::max(terms.obstacle, terms.lane);
  const double end_yaw = std::atan2(sn, c) + geo.origin.yaw;
  const double res = geo.resolution_m;
  if (near_goal) {
    terms.rotate_to_goal = std::abs(core::shortest_angular_distance(end_yaw, goal.yaw));
  } else {
    const std::size_t end = geo.index(cell);
    const bool end_reachable = path_dist_[end] != kUnreachable && goal_dist_[end] != kUnreachable;
    if (!end_reachable && !start_trapped) {
      return reject(Rejection::unreachable);
    }
    // A trapped start lies in the inscribed band, which the wavefront does not enter: a turn
    // on the spot or an escape step ends there too. Admissible (it gets no closer, see above),
    // but worse than any rollout that ends where the plan can be reached, so the robot turns
    // only when it cannot get out, and then to a heading it can get out by (free_heading).
    terms.path_distance =
        end_reachable ? res * static_cast<double>(path_dist_[end]) : kTrappedDistanceM;
    terms.goal_distance =
        end_reachable ? res * static_cast<double>(goal_dist_[end]) : kTrappedDistanceM;
    if (align) {
      const double ahead = p.forward_point_distance * inv_res;
      const core::Cell f{static_cast<int>(std::floor(x + ahead * c)),
                         static_cast<int>(std::floor(y + ahead * sn))};
      const std::size_t fi = geo.in_bounds(f) ? geo.index(f) : end;
      const bool ok = path_dist_[fi] != kUnreachable && goal_dist_[fi] != kUnreachable;
      terms.path_align = res * static_cast<double>(ok ? path_dist_[fi] : path_dist_[end]);
      terms.goal_align = res * static_cast<double>(ok ? goal_dist_[fi] : goal_dist_[end]);
    }
  }
  terms.oscillation = oscillation_term(s);
  terms.prefer_forward = s.v < 0.0 ? 1.0 : 0.0;
  const auto& k = p.critics;
  total = k.obstacle_scale * terms.obstacle + k.path_distance_bias * terms.path_distance +
          k.path_align_scale * terms.path_align + k.goal_distance_bias * terms.goal_distance +
          k.goal_align_scale * terms.goal_align + k.oscillation_scale * terms.oscillation +
          k.prefer_forward_scale * terms.prefer_forward +
          k.rotate_to_goal_scale * terms.rotate_to_goal;
  return true;
}

DwaResult DwaPlanner::compute(const DwaInput& input) {
  DwaResult result;
  if (input.costs == nullptr || input.costs->size() == 0 || !core::is_finite(input.pose) ||
      !core::is_finite(input.velocity)) {
    return result;
  }
  const config::DwaConfig& p = params_;
  const double period = 1.0 / p.controller_frequency;
  result.v_window = dynamic_window(input.velocity.v, period, linear_limits());
  result.w_window = dynamic_window(input.velocity.w, period, angular_limits());
  result.cmd = {result.v_window.nearest_zero(), result.w_window.nearest_zero()};
  const core::Grid<std::uint8_t>& costs = *input.costs;
  const core::GridGeometry& geo = costs.geometry();
  if (!geo.world_to_cell(input.pose.position())) {
    result.status = DwaStatus::pose_outside_costmap;
    return result;
  }
  prepare_footprint(geo.resolution_m);
  if (footprint_stamp_.size() != costs.size()) {
    footprint_stamp_.assign(costs.size(), 0);
    footprint_memo_.assign(costs.size(), 0);
    cycle_ = 0;
  }
  if (++cycle_ == 0) {  // wrapped: forget every stamp
    std::fill(footprint_stamp_.begin(), footprint_stamp_.end(), 0U);
    cycle_ = 1;
  }

  // Too close to something already? Then moves away from it (the lethal cells under the
  // footprint's ring) are let through within the robot's own footprint (see score()).
  trapped_ = false;
  away_ = {0.0, 0.0};
  if (const auto c0 = geo.world_to_cell(input.pose.position())) {
    const int centre = costs.at(*c0);
    if (centre != core::kUnknownCost &&
        (centre >= core::kInscribedCost || footprint_cost(costs, *c0) >= core::kLethalCost)) {
      for (const core::Cell off : ring_) {
        const core::Cell q{c0->x + off.x, c0->y + off.y};
        if (geo.in_bounds(q) && costs.at(q) >= core::kLethalCost &&
            costs.at(q) != core::kUnknownCost) {
          away_.x -= off.x;
          away_.y -= off.y;
        }
      }
      if (away_.x == 0.0 && away_.y == 0.0) {
        // Inscribed with nothing lethal on the ring: it is nearer, inside the footprint or
        // just beyond the ring (a lidar mark a cell off the wall), and every rollout would be
        // a collision from its first step. Away from the lethal cells within two cells more.
        const int reach = static_cast<int>(std::ceil(robot_radius_m_ / geo.resolution_m)) + 2;
        for (int dy = -reach; dy <= reach; ++dy) {
          for (int dx = -reach; dx <= reach; ++dx) {
            const core::Cell q{c0->x + dx, c0->y + dy};
            if (dx * dx + dy * dy <= reach * reach && geo.in_bounds(q) &&
                costs.at(q) >= core::kLethalCost && costs.at(q) != core::kUnknownCost) {
              away_.x -= dx;
              away_.y -= dy;
            }
          }
        }
      }
      trapped_ = away_.x != 0.0 || away_.y != 0.0;
      trapped_lethal_ = ring_lethal_count(costs, *c0);
    }
  }

  // Prune the plan: from the pose nearest the robot to the last pose still in the window.
  std::size_t first = input.path.size();
  double nearest = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < input.path.size(); ++k) {
    if (!geo.world_to_cell(input.path[k].position())) {
      continue;
    }
    const double d = core::distance(input.path[k].position(), input.pose.position());
    if (d < nearest) {
      nearest = d;
      first = k;
    }
  }
  if (first == input.path.size()) {
    result.status = DwaStatus::empty_path;
    return result;
  }
  std::size_t local_goal = first;
  double along = 0.0;
  while (local_goal + 1 < input.path.size() && along < p.forward_prune_distance &&
         geo.world_to_cell(input.path[local_goal + 1].position())) {
    along +=
        core::distance(input.path[local_goal].position(), input.path[local_goal + 1].position());
    ++local_goal;
  }
  const core::Pose2& goal = input.path.back();
  const bool goal_in_window = local_goal + 1 == input.path.size();
  if (latched_ && !(latched_goal_ == goal)) {
    latched_ = false;
  }
  const double to_goal = core::distance(input.pose.position(), goal.position());
  if (goal_in_window && to_goal <= p.xy_goal_tolerance) {
    latched_ = true;
    latched_goal_ = goal;
  }
  result.near_goal = latched_;
  if (latched_ &&
      std::abs(core::shortest_angular_distance(input.pose.yaw, goal.yaw)) <= p.yaw_goal_tolerance) {
    result.status = DwaStatus::goal_reached;
    return result;
  }
  // Alignment looks forward_point_distance past a rollout's end; near the goal that point lies
  // beyond it, so every rollout that reaches the goal is charged for "leaving" the path and
  // standing still wins. Dropping alignment only within forward_point_distance left a robot
  // parked just outside that ring (0.33 m from the goal, tolerance 0.25); the xy tolerance
  // on top covers the last approach.
  const bool align = !(goal_in_window && to_goal <= p.forward_point_distance + p.xy_goal_tolerance);
  if (!latched_) {
    prepare_maps(input, first, local_goal);
  }

  const int v_samples = latched_ ? 1 : p.vx_samples;
  double best = std::numeric_limits<double>::infinity();
  double best_moving = std::numeric_limits<double>::infinity();
  Sample chosen{};
  Sample chosen_moving{};
  CriticTerms terms;
  CriticTerms moving_terms;
  for (int i = 0; i < v_samples; ++i) {
    const double v = latched_ ? result.v_window.nearest_zero()
                              : sample_at(result.v_window, v_samples, i, result.v_window.hi);
    for (int j = 0; j < p.vth_samples; ++j) {
      const Sample s{v,
                     sample_at(result.w_window, p.vth_samples, j, result.w_window.nearest_zero())};
      ++result.evaluated;
      double total = 0.0;
      if (!score(input, s, latched_, align, goal, result, total, terms)) {
        continue;
      }
      ++result.admissible;
      if (total < best) {
        best = total;
        chosen = s;
        result.terms = terms;
      }
      if (std::abs(s.v) >= p.trans_stopped_velocity && total < best_moving) {
        best_moving = total;
        chosen_moving = s;
        moving_terms = terms;
      }
    }
  }
  if (result.admissible == 0) {
    turn_to_.reset();
    result.status = DwaStatus::no_admissible_trajectory;
    return result;
  }
  const bool can_move = best_moving < std::numeric_limits<double>::infinity();
  if (!latched_ && !can_move && !turn_to_) {
    turn_to_ = free_heading(input, align, goal);
    turn_origin_ = input.pose.position();
    turn_cycles_ = 0;
  }
  if (!latched_ && continue_turn(input, result)) {
    return result;
  }
  if (prefer_translation_cycles_ > 0) {
    --prefer_translation_cycles_;
    if (can_move) {
      best = best_moving;
      chosen = chosen_moving;
      result.terms = moving_terms;
    }
  }
  result.status = DwaStatus::ok;
  result.score = best;
  result.cmd = {chosen.v, chosen.w};
  remember_motion(input.pose, chosen);
  return result;
}

}  // namespace amr::planning
