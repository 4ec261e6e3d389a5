#include "amr/sim/metrics.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "amr/core/cost_values.hpp"
#include "amr/core/lane_rule.hpp"

namespace amr::sim {

namespace {

constexpr double kMovingSpeed = 0.05;     // [m/s] DESIGN.md: "while moving (|v| > 0.05 m/s)"
constexpr double kAgainstLaneCos = -0.4;  // DESIGN.md: cos(heading - lane) <= -0.4
// [m] a step displacement below this has no usable direction (sensor-free truth, so tiny).
constexpr double kMinMotionM = 1e-5;
constexpr double kWaitCellM = 1.0;         // [m] cells that name a place where robots stood still
constexpr std::size_t kMaxWaitPlaces = 8;  // the report names the longest waits only

std::string place_of(core::Vec2 p) {
  const auto centre = [](double v) { return (std::floor(v / kWaitCellM) + 0.5) * kWaitCellM; };
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(1);
  o << centre(p.x) << "," << centre(p.y);
  return o.str();
}

}  // namespace

MetricsRecorder::MetricsRecorder(Inputs inputs) : in_(std::move(inputs)) {
  metrics_.scenario = in_.scenario;
  for (const auto& region : in_.regions) {
    metrics_.regions[region.id] = {};
  }
}

double MetricsRecorder::world_gap_m(const core::Grid<std::uint8_t>& world, core::Vec2 centre,
                                    double radius_m, double horizon_m) noexcept {
  const auto& g = world.geometry();
  const double reach_cells = (radius_m + horizon_m) / g.resolution_m + 1.5;
  const core::Vec2 c = g.world_to_grid(centre);
  const int x0 = std::max(static_cast<int>(std::floor(c.x - reach_cells)), 0);
  const int x1 = std::min(static_cast<int>(std::ceil(c.x + reach_cells)), g.width - 1);
  const int y0 = std::max(static_cast<int>(std::floor(c.y - reach_cells)), 0);
  const int y1 = std::min(static_cast<int>(std::ceil(c.y + reach_cells)), g.height - 1);
  double nearest_sq = std::numeric_limits<double>::infinity();
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      if (world.at({x, y}) != core::kLethalCost) {
        continue;
      }
      const double dx = std::max({static_cast<double>(x) - c.x, 0.0, c.x - (x + 1.0)});
      const double dy = std::max({static_cast<double>(y) - c.y, 0.0, c.y - (y + 1.0)});
      nearest_sq = std::min(nearest_sq, dx * dx + dy * dy);
    }
  }
  const double gap = std::sqrt(nearest_sq) * g.resolution_m - radius_m;
  return std::clamp(gap, 0.0, horizon_m);
}

bool MetricsRecorder::touches_world(const core::Grid<std::uint8_t>& world, core::Vec2 centre,
                                    double radius_m) noexcept {
  const auto& g = world.geometry();
  const double reach_cells = radius_m / g.resolution_m + 1.5;
  const core::Vec2 c = g.world_to_grid(centre);
  const int x0 = static_cast<int>(std::floor(c.x - reach_cells));
  const int x1 = static_cast<int>(std::ceil(c.x + reach_cells));
  const int y0 = static_cast<int>(std::floor(c.y - reach_cells));
  const int y1 = static_cast<int>(std::ceil(c.y + reach_cells));
  const double r_cells = radius_m / g.resolution_m;
  for (int y = std::max(y0, 0); y <= std::min(y1, g.height - 1); ++y) {
    for (int x = std::max(x0, 0); x <= std::min(x1, g.width - 1); ++x) {
      if (world.at({x, y}) != core::kLethalCost) {
        continue;
      }
      // Distance from the centre to the cell square, in cell units.
      const double dx = std::max({static_cast<double>(x) - c.x, 0.0, c.x - (x + 1.0)});
      const double dy = std::max({static_cast<double>(y) - c.y, 0.0, c.y - (y + 1.0)});
      if (dx * dx + dy * dy <= r_cells * r_cells) {
        return true;
      }
    }
  }
  return false;
}

void MetricsRecorder::record(double sim_time_s, double dt_s,
                             const std::vector<RobotSample>& robots) {
  metrics_.sim_time_s = sim_time_s;
  for (const auto& r : robots) {
    auto& m = metrics_.robots[r.id];
    const core::Vec2 p = r.pose.position();
    // Direction of motion: the true displacement over the step; the heading (flipped when
    // reversing) only when the robot did not move measurably.
    double motion_dir = r.speed_m_s >= 0.0 ? r.pose.yaw : r.pose.yaw + M_PI;
    if (const auto it = last_pose_.find(r.id); it != last_pose_.end()) {
      const core::Vec2 d = p - it->second.position();
      m.path_length_m += core::distance(it->second.position(), p);
      if (d.x * d.x + d.y * d.y > kMinMotionM * kMinMotionM) {
        motion_dir = std::atan2(d.y, d.x);
      }
    }
    last_pose_[r.id] = r.pose;
    const bool moving = std::abs(r.speed_m_s) > kMovingSpeed;
    m.abandoned = r.abandoned;
    if (r.plan_done && !m.reached) {
      m.reached = true;
      m.time_s = sim_time_s;
    }
    const bool waiting = !r.plan_done && !r.mission_over && !r.dwelling && !moving;
    if (waiting) {
      m.wait_s += dt_s;
    }
    track_wait(r, waiting, dt_s);
    track_progress(r, sim_time_s);
    if (in_.prohibition != nullptr) {
      const auto v = in_.prohibition->value_at(p);
      if (v && *v == core::kLethalCost) {
        m.prohibited_s += dt_s;
      }
    }
    if (in_.lanes != nullptr && moving) {
      const auto lane = in_.lanes->value_at(p);
      if (lane && *lane <= core::kMaxLanePixel) {
        if (std::cos(motion_dir - core::lane_pixel_to_rad(*lane)) <= kAgainstLaneCos) {
          m.lane_violation_s += dt_s;
        }
      }
    }
    if (r.estimate) {
      const core::Vec2 truth = r.estimate_truth ? r.estimate_truth->position() : p;
      squared_error_sum_[r.id] += std::pow(core::distance(r.estimate->position(), truth), 2);
      ++estimate_count_[r.id];
    }
    const double gap = world_gap_m(*in_.world, p, r.radius_m, kClearanceHorizonM);
    m.min_clearance_m = clearance_seen_[r.id] ? std::min(m.min_clearance_m, gap) : gap;
    clearance_seen_[r.id] = true;
    // World contact events.
    const bool touching = touches_world(*in_.world, p, r.radius_m);
    bool& was = touching_world_[r.id];
    if (touching && !was) {
      ++metrics_.collisions;
    }
    was = touching;
    // Regions: entries by centre inside the polygon.
    for (const auto& region : in_.regions) {
      bool& inside = inside_region_[region.id][r.id];
      const bool now_inside = region.contains(p);
      if (now_inside && !inside) {
        metrics_.regions[region.id].entries.push_back(r.id);
      }
      inside = now_inside;
    }
  }
  for (const auto& region : in_.regions) {
    int occupancy = 0;
    for (const auto& [id, inside] : inside_region_[region.id]) {
      occupancy += inside ? 1 : 0;
    }
    auto& rm = metrics_.regions[region.id];
    rm.max_occupancy = std::max(rm.max_occupancy, occupancy);
    if (occupancy >= 2) {
      ++metrics_.region_violations;
    }
  }
  // Robot pairs: separation and contact events.
  for (std::size_t i = 0; i < robots.size(); ++i) {
    for (std::size_t j = i + 1; j < robots.size(); ++j) {
      const double gap = core::distance(robots[i].pose.position(), robots[j].pose.position()) -
                         robots[i].radius_m - robots[j].radius_m;
      if (!have_separation_ || gap < metrics_.min_separation_m) {
        metrics_.min_separation_m = gap;
        have_separation_ = true;
      }
      bool& was = touching_pair_[{robots[i].id, robots[j].id}];
      const bool touching = gap <= 0.0;
      if (touching && !was) {
        ++metrics_.collisions;
      }
      was = touching;
    }
  }
}

void MetricsRecorder::track_wait(const RobotSample& r, bool waiting, double dt_s) {
  if (!waiting) {
    return;
  }
  const std::string place =
      r.waiting_for_region.empty() ? place_of(r.pose.position()) : "region " + r.waiting_for_region;
  WaitPlace& w = wait_places_[place];
  w.place = place;
  w.wait_s += dt_s;
  if (std::find(w.robots.begin(), w.robots.end(), r.id) == w.robots.end()) {
    w.robots.push_back(r.id);
  }
}

void MetricsRecorder::track_progress(const RobotSample& r, double sim_time_s) {
  Progress& pr = progress_[r.id];
  const core::Vec2 p = r.pose.position();
  const bool active = !r.plan_done && !r.mission_over && !r.dwelling;
  const auto close_episode = [&] {
    if (pr.episode >= 0) {
      auto& e = metrics_.stuck[static_cast<std::size_t>(pr.episode)];
      e.duration_s = sim_time_s - e.start_s;
      e.recovered = true;
      pr.episode = -1;
    }
  };
  if (!active) {
    close_episode();
    pr.active = false;
    return;
  }
  if (!pr.active || core::distance(p, pr.anchor) > kStuckRadiusM) {
    close_episode();
    pr.active = true;
    pr.anchor = p;
    pr.anchor_s = sim_time_s;
    pr.anchor_activity = r.activity;
    return;
  }
  if (pr.episode < 0 && sim_time_s - pr.anchor_s >= kStuckWindowS - 1e-9) {
    StuckEpisode e;
    e.robot = r.id;
    e.start_s = pr.anchor_s;
    e.where = pr.anchor;
    e.activity = r.activity.empty() ? pr.anchor_activity : r.activity;
    pr.episode = static_cast<int>(metrics_.stuck.size());
    metrics_.stuck.push_back(std::move(e));
    ++metrics_.robots[r.id].stuck_episodes;
  }
}

Metrics MetricsRecorder::finish(double wall_time_s, bool time_limit_hit) {
  metrics_.wall_time_s = wall_time_s;
  for (auto& e : metrics_.stuck) {
    if (!e.recovered && progress_[e.robot].episode >= 0) {
      e.duration_s = metrics_.sim_time_s - e.start_s;
    }
  }
  metrics_.waits.clear();
  for (const auto& [place, w] : wait_places_) {
    metrics_.waits.push_back(w);
  }
  std::stable_sort(metrics_.waits.begin(), metrics_.waits.end(),
                   [](const WaitPlace& a, const WaitPlace& b) { return a.wait_s > b.wait_s; });
  if (metrics_.waits.size() > kMaxWaitPlaces) {
    metrics_.waits.resize(kMaxWaitPlaces);
  }
  bool all_reached = !metrics_.robots.empty();
  for (auto& [id, m] : metrics_.robots) {
    all_reached = all_reached && m.reached;
    const auto n = estimate_count_[id];
    m.loc_rmse_m = n > 0 ? std::sqrt(squared_error_sum_[id] / static_cast<double>(n)) : 0.0;
  }
  metrics_.completed = all_reached;
  metrics_.deadlock = time_limit_hit && !all_reached;
  if (!have_separation_) {
    metrics_.min_separation_m = 0.0;  // a single robot has no pair
  }
  return metrics_;
}

std::string to_json(const Metrics& m) {
  nlohmann::ordered_json j;
  j["scenario"] = m.scenario;
  j["completed"] = m.completed;
  j["deadlock"] = m.deadlock;
  j["sim_time_s"] = m.sim_time_s;
  j["wall_time_s"] = m.wall_time_s;
  j["collisions"] = m.collisions;
  j["min_separation_m"] = m.min_separation_m;
  j["robots"] = nlohmann::ordered_json::object();
  for (const auto& [id, r] : m.robots) {
    j["robots"][id] = {{"reached", r.reached},
                       {"time_s", r.time_s},
                       {"path_length_m", r.path_length_m},
                       {"prohibited_s", r.prohibited_s},
                       {"lane_violation_s", r.lane_violation_s},
                       {"wait_s", r.wait_s},
                       {"loc_rmse_m", r.loc_rmse_m},
                       {"min_clearance_m", r.min_clearance_m},
                       {"abandoned", r.abandoned},
                       {"stuck_episodes", r.stuck_episodes}};
  }
  j["regions"] = nlohmann::ordered_json::object();
  for (const auto& [id, r] : m.regions) {
    j["regions"][id] = {{"max_occupancy", r.max_occupancy}, {"entries", r.entries}};
  }
  // Beyond DESIGN.md's list: the fleet suite's figures (docs/fleet-suite.md).
  j["region_violations"] = m.region_violations;
  j["stuck"] = nlohmann::ordered_json::array();
  for (const auto& e : m.stuck) {
    j["stuck"].push_back({{"robot", e.robot},
                          {"start_s", e.start_s},
                          {"duration_s", e.duration_s},
                          {"x", e.where.x},
                          {"y", e.where.y},
                          {"activity", e.activity},
                          {"recovered", e.recovered}});
  }
  j["waits"] = nlohmann::ordered_json::array();
  for (const auto& w : m.waits) {
    j["waits"].push_back({{"place", w.place}, {"wait_s", w.wait_s}, {"robots", w.robots}});
  }
  return j.dump(2) + "\n";
}

}  // namespace amr::sim
