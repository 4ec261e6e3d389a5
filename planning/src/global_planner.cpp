#include "amr/planning/global_planner.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "amr/core/angles.hpp"
#include "amr/core/cost_values.hpp"

namespace amr::planning {

namespace {

constexpr int kBlocked = GlobalPlanner::kBlockedCost;
constexpr std::uint32_t kNoPos = std::numeric_limits<std::uint32_t>::max();
constexpr std::size_t kLaneTableSize = static_cast<std::size_t>(core::kMaxLanePixel) + 2;
constexpr std::array<int, 8> kDx{1, 1, 0, -1, -1, -1, 0, 1};
constexpr std::array<int, 8> kDy{0, 1, 1, 1, 0, -1, -1, -1};
constexpr double kSqrt2 = 1.4142135623730951;
constexpr std::array<double, 8> kLen{1.0, kSqrt2, 1.0, kSqrt2, 1.0, kSqrt2, 1.0, kSqrt2};

float octile(int dx, int dy) noexcept {
  const int ax = std::abs(dx);
  const int ay = std::abs(dy);
  const int lo = std::min(ax, ay);
  const int hi = std::max(ax, ay);
  return static_cast<float>(static_cast<double>(hi) + (kSqrt2 - 1.0) * static_cast<double>(lo));
}

int direction_of(int dx, int dy) noexcept {
  for (int d = 0; d < 8; ++d) {
    if (kDx[static_cast<std::size_t>(d)] == dx && kDy[static_cast<std::size_t>(d)] == dy) {
      return d;
    }
  }
  return -1;
}

}  // namespace

std::string_view to_string(PlanStatus status) noexcept {
  switch (status) {
    case PlanStatus::ok:
      return "ok";
    case PlanStatus::invalid_input:
      return "invalid input (non-finite pose, empty costmap or lane mask of another geometry)";
    case PlanStatus::start_outside_map:
      return "start outside the costmap";
    case PlanStatus::goal_outside_map:
      return "goal outside the costmap";
    case PlanStatus::goal_blocked:
      return "goal cell is not traversable";
    case PlanStatus::no_path:
      return "no traversable route to the goal";
  }
  return "unknown";
}

GlobalPlannerParams GlobalPlannerParams::from_config(const config::PlannerConfig& config,
                                                     const core::LaneRule& lane_rule) {
  GlobalPlannerParams p;
  p.neutral_cost = config.neutral_cost;
  p.cost_factor = config.cost_factor;
  p.lethal_cost = config.lethal_cost;
  p.allow_unknown = config.allow_unknown;
  p.unknown_cost = config.unknown_cost;
  p.lane_aware = config.lane_aware;
  p.smooth_path = config.smooth_path;
  p.region_policy = config.region_policy == "avoid" ? RegionPolicy::avoid : RegionPolicy::stop;
  p.region_stop_distance_m = config.region_stop_distance_m;
  p.goal_tolerance_m = config.goal_tolerance_m;
  p.lane_rule = lane_rule;
  return p;
}

GlobalPlanner::GlobalPlanner(GlobalPlannerParams params) : params_(params) {
  rebuild_raw_cost_table();
  for (auto& table : lane_table_) {
    table.resize(kLaneTableSize, core::kFreeCost);
  }
}

void GlobalPlanner::set_params(const GlobalPlannerParams& params) {
  params_ = params;
  lane_table_valid_ = false;
  rebuild_raw_cost_table();
}

void GlobalPlanner::reserve(std::size_t cell_count) {
  if (nodes_.size() >= cell_count) {
    return;
  }
  nodes_.assign(cell_count, Node{0.0F, 0, 0});
  pos_.assign(cell_count, kNoPos);
  avoided_.assign(cell_count, 0);
  heap_.reserve(cell_count);
  effective_.reserve(cell_count);
  waypoints_.reserve(cell_count);
  generation_ = 0;
  any_avoided_ = false;
}

void GlobalPlanner::rebuild_lane_table(double origin_yaw_rad) {
  for (std::size_t d = 0; d < 8; ++d) {
    const double yaw =
        origin_yaw_rad + std::atan2(static_cast<double>(kDy[d]), static_cast<double>(kDx[d]));
    for (std::size_t pixel = 0; pixel < kLaneTableSize; ++pixel) {
      const auto value =
          pixel + 1 < kLaneTableSize ? static_cast<std::uint16_t>(pixel) : core::kNoLane;
      lane_table_[d][pixel] = core::lane_pixel_cost(yaw, value, params_.lane_rule);
    }
  }
  lane_table_yaw_ = origin_yaw_rad;
  lane_table_valid_ = true;
}

void GlobalPlanner::rebuild_raw_cost_table() noexcept {
  for (std::size_t raw = 0; raw < raw_cost_table_.size(); ++raw) {
    const int value = static_cast<int>(raw);
    if (value == core::kUnknownCost) {
      raw_cost_table_[raw] = params_.allow_unknown ? params_.unknown_cost : kBlocked;
    } else {
      raw_cost_table_[raw] = value >= params_.lethal_cost ? kBlocked : value;
    }
  }
}

int GlobalPlanner::lane_cost(const PlanRequest& request, int direction, std::uint32_t from,
                             std::uint32_t to) const noexcept {
  if (!params_.lane_aware || request.lanes == nullptr) {
    return 0;
  }
  const auto& table = lane_table_[static_cast<std::size_t>(direction)];
  const auto index = [](std::uint16_t pixel) {
    return pixel <= core::kMaxLanePixel ? static_cast<std::size_t>(pixel) : kLaneTableSize - 1;
  };
  const auto& lanes = *request.lanes;
  return std::max(table[index(lanes[from])], table[index(lanes[to])]);
}

void GlobalPlanner::mark_avoided_regions(const PlanRequest& request) {
  if (any_avoided_) {
    std::fill(avoided_.begin(), avoided_.end(), std::uint8_t{0});
    any_avoided_ = false;
  }
  if (params_.region_policy != RegionPolicy::avoid) {
    return;
  }
  const core::GridGeometry& geo = request.costs->geometry();
  for (const RegionView& view : request.regions) {
    if (view.held || view.region == nullptr) {
      continue;
    }
    const core::Region& region = *view.region;
    const core::Bounds2 b = region.hull.bounds();
    // Cell range of the grown bounding box, taken over all four corners (the grid may rotate).
    int x0 = geo.width;
    int y0 = geo.height;
    int x1 = -1;
    int y1 = -1;
    const double m = region.margin_m + geo.resolution_m;
    for (const core::Vec2 corner :
         {core::Vec2{b.min.x - m, b.min.y - m}, core::Vec2{b.max.x + m, b.min.y - m},
          core::Vec2{b.min.x - m, b.max.y + m}, core::Vec2{b.max.x + m, b.max.y + m}}) {
      const core::Cell c = geo.world_to_cell_unchecked(corner);
      x0 = std::min(x0, c.x);
      y0 = std::min(y0, c.y);
      x1 = std::max(x1, c.x);
      y1 = std::max(y1, c.y);
    }
    x0 = std::max(x0, 0);
    y0 = std::max(y0, 0);
    x1 = std::min(x1, geo.width - 1);
    y1 = std::min(y1, geo.height - 1);
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        if (region.in_inflation_region(geo.cell_center({x, y}))) {
          avoided_[geo.index({x, y})] = 1;
          any_avoided_ = true;
        }
      }
    }
  }
}

PlanStatus GlobalPlanner::plan(const PlanRequest& request, GlobalPlan& out) {
  out.clear();
  if (request.costs == nullptr || request.costs->size() == 0 || !core::is_finite(request.start) ||
      !core::is_finite(request.goal)) {
    return PlanStatus::invalid_input;
  }
  const core::Grid<std::uint8_t>& costs = *request.costs;
  const core::GridGeometry& geo = costs.geometry();
  if (request.lanes != nullptr && !request.lanes->geometry().same_as(geo)) {
    return PlanStatus::invalid_input;
  }
  const auto start_cell = geo.world_to_cell(request.start.position());
  if (!start_cell) {
    return PlanStatus::start_outside_map;
  }
  const auto goal_cell = geo.world_to_cell(request.goal.position());
  if (!goal_cell) {
    return PlanStatus::goal_outside_map;
  }
  reserve(costs.size());
  if (params_.lane_aware && request.lanes != nullptr &&
      (!lane_table_valid_ || lane_table_yaw_ != geo.origin.yaw)) {
    rebuild_lane_table(geo.origin.yaw);
  }
  mark_avoided_regions(request);
  const auto start = static_cast<std::uint32_t>(geo.index(*start_cell));
  auto goal = static_cast<std::uint32_t>(geo.index(*goal_cell));
  PlanRequest planned = request;  // the goal it ends at: the request's, or its stand-in
  bool substituted = false;
  if (cell_cost(costs, goal) == kBlocked) {
    const auto stand_in = stand_in_goal(costs, *goal_cell, request.start.position());
    if (!stand_in) {
      return PlanStatus::goal_blocked;
    }
    goal = *stand_in;
    const core::Vec2 at = geo.cell_center(geo.cell_of_index(goal));
    planned.goal = {at.x, at.y, request.goal.yaw};
    substituted = true;
  }
  if (!search(planned, start, goal, out)) {
    out.grid_path.clear();
    return PlanStatus::no_path;
  }
  if (params_.smooth_path) {
    smooth_and_emit(planned, out);
  } else {
    emit_grid_path(planned, out);
  }
  find_region_stops(planned, out);
  out.goal_substituted = substituted;
  return PlanStatus::ok;
}

std::optional<std::uint32_t> GlobalPlanner::stand_in_goal(const core::Grid<std::uint8_t>& costs,
                                                          core::Cell goal, core::Vec2 start) const {
  const core::GridGeometry& geo = costs.geometry();
  const int r = static_cast<int>(std::floor(params_.goal_tolerance_m / geo.resolution_m));
  if (r <= 0) {
    return std::nullopt;
  }
  // Near the goal, and on the side the robot comes from rather than behind what blocks the
  // goal: a quarter of the distance to the start counts too. Around a robot standing on the
  // goal the free cells form a ring whose near side is then chosen.
  std::optional<std::uint32_t> best;
  double best_score = 0.0;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const core::Cell c{goal.x + dx, goal.y + dy};
      const int d2 = dx * dx + dy * dy;
      if (d2 > r * r || !geo.in_bounds(c)) {
        continue;
      }
      const auto index = static_cast<std::uint32_t>(geo.index(c));
      if (cell_cost(costs, index) == kBlocked) {
        continue;
      }
      const double score = std::sqrt(static_cast<double>(d2)) * geo.resolution_m +
                           0.25 * core::distance(geo.cell_center(c), start);
      if (!best || score < best_score) {
        best = index;
        best_score = score;
      }
    }
  }
  return best;
}

bool GlobalPlanner::search(const PlanRequest& request, std::uint32_t start, std::uint32_t goal,
                           GlobalPlan& out) {
  const core::Grid<std::uint8_t>& costs = *request.costs;
  const int width = costs.width();
  const int height = costs.height();
  if (generation_ >= (std::numeric_limits<std::uint32_t>::max() / 2) - 1) {
    for (Node& n : nodes_) {
      n.stamp = 0;
    }
    generation_ = 0;
  }
  ++generation_;
  const std::uint32_t seen = 2 * generation_;
  const std::uint32_t closed = seen + 1;
  const int gx = static_cast<int>(goal % static_cast<std::uint32_t>(width));
  const int gy = static_cast<int>(goal / static_cast<std::uint32_t>(width));
  const auto neutral = static_cast<float>(params_.neutral_cost);
  const auto heuristic = [&](int x, int y) { return neutral * octile(x - gx, y - gy); };
  std::array<float, 8> step_base{};
  std::array<float, 8> step_factor{};
  for (std::size_t d = 0; d < 8; ++d) {
    step_base[d] = static_cast<float>(kLen[d] * params_.neutral_cost);
    step_factor[d] = static_cast<float>(kLen[d] * params_.cost_factor);
  }

  heap_.clear();
  nodes_[start].g = 0.0F;
  nodes_[start].parent = start;
  nodes_[start].stamp = seen;
  pos_[start] = kNoPos;
  const int sx = static_cast<int>(start % static_cast<std::uint32_t>(width));
  const int sy = static_cast<int>(start / static_cast<std::uint32_t>(width));
  heap_push_or_decrease(start, heuristic(sx, sy));
  std::size_t expanded = 0;
  bool found = false;
  while (!heap_.empty()) {
    const std::uint32_t c = heap_pop();
    nodes_[c].stamp = closed;
    ++expanded;
    if (c == goal) {
      found = true;
      break;
    }
    const int cx = static_cast<int>(c % static_cast<std::uint32_t>(width));
    const int cy = static_cast<int>(c / static_cast<std::uint32_t>(width));
    // The eight neighbours' entry costs, read once: a diagonal move's corner check reuses
    // its two orthogonal neighbours' instead of reading the grid again.
    std::array<int, 8> ncosts{};
    const bool interior = cx > 0 && cy > 0 && cx + 1 < width && cy + 1 < height;
    for (std::size_t d = 0; d < 8; ++d) {
      const int nx = cx + kDx[d];
      const int ny = cy + kDy[d];
      ncosts[d] = interior || (nx >= 0 && ny >= 0 && nx < width && ny < height)
                      ? cell_cost(costs, static_cast<std::uint32_t>(ny * width + nx))
                      : kBlocked;
    }
    for (int d = 0; d < 8; ++d) {
      const auto du = static_cast<std::size_t>(d);
      const int ncost = ncosts[du];
      if (ncost == kBlocked) {
        continue;
      }
      // Diagonal d lies between the orthogonal directions d - 1 and d + 1 (kDx / kDy order).
      if ((d & 1) != 0 && (ncosts[du - 1] == kBlocked || ncosts[(du + 1) & 7U] == kBlocked)) {
        continue;
      }
      const int nx = cx + kDx[du];
      const int ny = cy + kDy[du];
      const auto n = static_cast<std::uint32_t>(ny * width + nx);
      if (nodes_[n].stamp == closed) {
        continue;
      }
      const int lane = lane_cost(request, d, c, n);
      if (lane >= params_.lethal_cost) {
        continue;
      }
      const int effective = std::max(ncost, lane);
      const float g = nodes_[c].g + step_base[du] + step_factor[du] * static_cast<float>(effective);
      if (nodes_[n].stamp != seen || g < nodes_[n].g) {
        nodes_[n].g = g;
        nodes_[n].parent = c;
        const bool is_new = nodes_[n].stamp != seen;
        nodes_[n].stamp = seen;
        if (is_new) {
          pos_[n] = kNoPos;
        }
        heap_push_or_decrease(n, g + heuristic(nx, ny));
      }
    }
  }
  out.expanded = expanded;
  if (!found) {
    return false;
  }
  out.cost = static_cast<double>(nodes_[goal].g);
  for (std::uint32_t c = goal;; c = nodes_[c].parent) {
    out.grid_path.push_back(c);
    if (c == start) {
      break;
    }
  }
  std::reverse(out.grid_path.begin(), out.grid_path.end());
  // The cost each path cell was entered with, for the smoother's "never cut through higher
  // cost" rule.
  effective_.clear();
  effective_.push_back(static_cast<std::uint8_t>(
      std::min(cell_cost(costs, start), static_cast<int>(core::kLethalCost))));
  for (std::size_t k = 1; k < out.grid_path.size(); ++k) {
    const std::uint32_t a = out.grid_path[k - 1];
    const std::uint32_t b = out.grid_path[k];
    const int d = direction_of(static_cast<int>(b % static_cast<std::uint32_t>(width)) -
                                   static_cast<int>(a % static_cast<std::uint32_t>(width)),
                               static_cast<int>(b / static_cast<std::uint32_t>(width)) -
                                   static_cast<int>(a / static_cast<std::uint32_t>(width)));
    const int e = std::max(cell_cost(costs, b), lane_cost(request, d, a, b));
    effective_.push_back(static_cast<std::uint8_t>(std::min(e, 255)));
  }
  return true;
}

std::uint64_t GlobalPlanner::heap_key(float f, std::uint32_t cell) noexcept {
  // f is non-negative, so its IEEE bit pattern orders like the value; equal f falls back to
  // the cell index, which keeps the order total and the search deterministic.
  return (static_cast<std::uint64_t>(std::bit_cast<std::uint32_t>(f)) << 32U) | cell;
}

void GlobalPlanner::heap_push_or_decrease(std::uint32_t cell, float f) {
  std::size_t i = pos_[cell];
  const HeapEntry e = heap_key(f, cell);
  if (i == kNoPos) {
    i = heap_.size();
    heap_.push_back(e);
  }
  // A decrease only ever lowers the key, so both cases sift up.
  while (i > 0) {
    const std::size_t parent = (i - 1) / 2;
    if (heap_[parent] <= e) {
      break;
    }
    heap_[i] = heap_[parent];
    pos_[cell_of(heap_[i])] = static_cast<std::uint32_t>(i);
    i = parent;
  }
  heap_[i] = e;
  pos_[cell] = static_cast<std::uint32_t>(i);
}

std::uint32_t GlobalPlanner::heap_pop() {
  const std::uint32_t top = cell_of(heap_.front());
  pos_[top] = kNoPos;
  const HeapEntry last = heap_.back();
  heap_.pop_back();
  const std::size_t n = heap_.size();
  if (n == 0) {
    return top;
  }
  // Floyd's pop: walk the hole down along the smaller child to a leaf (one comparison per
  // level instead of two), then sift the former last entry up from there; it rarely moves.
  std::size_t i = 0;
  for (std::size_t child = 1; child < n; child = 2 * i + 1) {
    if (child + 1 < n && heap_[child + 1] < heap_[child]) {
      ++child;
    }
    heap_[i] = heap_[child];
    pos_[cell_of(heap_[i])] = static_cast<std::uint32_t>(i);
    i = child;
  }
  while (i > 0) {
    const std::size_t parent = (i - 1) / 2;
    if (heap_[parent] <= last) {
      break;
    }
    heap_[i] = heap_[parent];
    pos_[cell_of(heap_[i])] = static_cast<std::uint32_t>(i);
    i = parent;
  }
  heap_[i] = last;
  pos_[cell_of(last)] = static_cast<std::uint32_t>(i);
  return top;
}

}  // namespace amr::planning
