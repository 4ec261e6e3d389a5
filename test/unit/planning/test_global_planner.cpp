#include "amr/planning/global_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <queue>
#include <random>
#include <vector>

#include "amr/core/angles.hpp"
#include "amr/core/cost_values.hpp"
#include "amr/test_support/alloc_counter.hpp"
#include "test_costmaps.hpp"

namespace amr::planning {
namespace {

using test::add_box;
using test::free_costmap;

/// Independent reference: Dijkstra over the cost model documented on GlobalPlannerParams.
double dijkstra_cost(const core::Grid<std::uint8_t>& costs, const core::Grid<std::uint16_t>* lanes,
                     const GlobalPlannerParams& p, core::Cell start, core::Cell goal) {
  const auto& geo = costs.geometry();
  const auto blocked = [&](core::Cell c) {
    const int raw = costs.at(c);
    if (raw == core::kUnknownCost) {
      return !p.allow_unknown;
    }
    return raw >= p.lethal_cost;
  };
  const auto cost_of = [&](core::Cell c) {
    const int raw = costs.at(c);
    return raw == core::kUnknownCost ? p.unknown_cost : raw;
  };
  std::vector<double> dist(geo.cell_count(), std::numeric_limits<double>::infinity());
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  dist[geo.index(start)] = 0.0;
  queue.push({0.0, geo.index(start)});
  while (!queue.empty()) {
    const auto [d, i] = queue.top();
    queue.pop();
    if (d > dist[i]) {
      continue;
    }
    const core::Cell c = geo.cell_of_index(i);
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) {
          continue;
        }
        const core::Cell n{c.x + dx, c.y + dy};
        if (!geo.in_bounds(n) || blocked(n)) {
          continue;
        }
        if (dx != 0 && dy != 0 && (blocked({c.x + dx, c.y}) || blocked({c.x, c.y + dy}))) {
          continue;
        }
        int lane = 0;
        if (lanes != nullptr && p.lane_aware) {
          const double yaw = std::atan2(dy, dx);
          lane = std::max(core::lane_pixel_cost(yaw, lanes->at(c), p.lane_rule),
                          core::lane_pixel_cost(yaw, lanes->at(n), p.lane_rule));
          if (lane >= p.lethal_cost) {
            continue;
          }
        }
        const double len = (dx != 0 && dy != 0) ? std::sqrt(2.0) : 1.0;
        const double nd = d + len * (p.neutral_cost + p.cost_factor * std::max(cost_of(n), lane));
        if (nd < dist[geo.index(n)]) {
          dist[geo.index(n)] = nd;
          queue.push({nd, geo.index(n)});
        }
      }
    }
  }
  return dist[geo.index(goal)];
}

core::Grid<std::uint8_t> random_costs(std::mt19937& rng, int size) {
  auto grid = free_costmap(size, size, 0.1);
  std::uniform_int_distribution<int> kind(0, 99);
  std::uniform_int_distribution<int> graded(1, 252);
  for (std::size_t i = 0; i < grid.size(); ++i) {
    const int k = kind(rng);
    grid[i] = k < 15   ? core::kLethalCost
              : k < 18 ? core::kUnknownCost
              : k < 20 ? core::kInscribedCost
              : k < 50 ? static_cast<std::uint8_t>(graded(rng))
                       : core::kFreeCost;
  }
  return grid;
}

TEST(GlobalPlanner, MatchesDijkstraOnRandomGrids) {
  std::mt19937 rng(20261214);
  GlobalPlannerParams params;
  params.smooth_path = false;
  GlobalPlanner planner(params);
  GlobalPlan plan;
  int solved = 0;
  for (int trial = 0; trial < 40; ++trial) {
    auto costs = random_costs(rng, 48);
    core::Grid<std::uint16_t> lanes(costs.geometry(), core::kNoLane);
    const bool with_lanes = trial % 2 == 1;
    if (with_lanes) {
      std::uniform_int_distribution<int> angle(0, 35999);
      std::uniform_int_distribution<int> has(0, 2);
      for (std::size_t i = 0; i < lanes.size(); ++i) {
        lanes[i] = has(rng) == 0 ? static_cast<std::uint16_t>(angle(rng)) : core::kNoLane;
      }
    }
    std::uniform_int_distribution<int> coord(0, 47);
    const core::Cell s{coord(rng), coord(rng)};
    core::Cell g{coord(rng), coord(rng)};
    costs.at(g) = core::kFreeCost;
    PlanRequest request;
    request.start = {costs.geometry().cell_center(s).x, costs.geometry().cell_center(s).y, 0.0};
    request.goal = {costs.geometry().cell_center(g).x, costs.geometry().cell_center(g).y, 0.0};
    request.costs = &costs;
    request.lanes = with_lanes ? &lanes : nullptr;
    const PlanStatus status = planner.plan(request, plan);
    const double reference = dijkstra_cost(costs, request.lanes, params, s, g);
    if (std::isinf(reference)) {
      EXPECT_EQ(status, PlanStatus::no_path) << "trial " << trial;
      continue;
    }
    ASSERT_EQ(status, PlanStatus::ok) << "trial " << trial;
    EXPECT_NEAR(plan.cost, reference, 1e-4 * reference + 1e-3) << "trial " << trial;
    ASSERT_EQ(plan.grid_path.front(), costs.geometry().index(s));
    ASSERT_EQ(plan.grid_path.back(), costs.geometry().index(g));
    ++solved;
  }
  EXPECT_GE(solved, 20);  // the random grids must exercise real searches
}

/// A square ring corridor round a central block, one-way counter-clockwise: bottom leg east,
/// right leg north, top leg west, left leg south; corners at the diagonal between the legs.
struct OneWayLoop {
  core::Grid<std::uint8_t> costs = free_costmap(100, 100, 0.1);
  core::Grid<std::uint16_t> lanes{costs.geometry(), core::kNoLane};

  OneWayLoop() {
    add_box(costs, 2.0, 2.0, 8.0, 8.0);  // the central block
    for (int y = 0; y < 100; ++y) {
      for (int x = 0; x < 100; ++x) {
        const bool bottom = y < 20;
        const bool top = y >= 80;
        const bool left = x < 20;
        const bool right = x >= 80;
        std::uint16_t lane = core::kNoLane;
        if (bottom && right) {
          lane = 4500;
        } else if (top && right) {
          lane = 13500;
        } else if (top && left) {
          lane = 22500;
        } else if (bottom && left) {
          lane = 31500;
        } else if (bottom) {
          lane = 0;
        } else if (right) {
          lane = 9000;
        } else if (top) {
          lane = 18000;
        } else if (left) {
          lane = 27000;
        }
        lanes.at({x, y}) = lane;
      }
    }
  }
};

double path_length(const GlobalPlan& plan) {
  double length = 0.0;
  for (std::size_t i = 1; i < plan.poses.size(); ++i) {
    length += core::distance(plan.poses[i - 1].position(), plan.poses[i].position());
  }
  return length;
}

void expect_never_against_lane(const OneWayLoop& loop, const GlobalPlan& plan) {
  const core::LaneRule rule;
  for (std::size_t i = 1; i < plan.poses.size(); ++i) {
    const core::Vec2 a = plan.poses[i - 1].position();
    const core::Vec2 b = plan.poses[i].position();
    if (core::distance(a, b) < 1e-9) {
      continue;
    }
    const double travel = std::atan2(b.y - a.y, b.x - a.x);
    for (const core::Vec2 p : {a, b}) {
      const auto lane = loop.lanes.value_at(p);
      ASSERT_TRUE(lane.has_value());
      ASSERT_LT(core::lane_pixel_cost(travel, *lane, rule), core::kLethalCost)
          << "against the lane at (" << p.x << ", " << p.y << ")";
    }
  }
}

TEST(GlobalPlanner, FollowsOneWayLaneWhenItAgrees) {
  OneWayLoop loop;
  GlobalPlanner planner;
  GlobalPlan plan;
  PlanRequest request{{1.0, 1.0, 0.0}, {9.0, 1.0, 0.0}, &loop.costs, &loop.lanes, {}};
  ASSERT_EQ(planner.plan(request, plan), PlanStatus::ok);
  expect_never_against_lane(loop, plan);
  EXPECT_LT(path_length(plan), 8.5);  // straight along the bottom leg
}

TEST(GlobalPlanner, GoesRoundTheLoopWhenTheStraightLineRunsAgainstTheLane) {
  OneWayLoop loop;
  for (const bool smooth : {false, true}) {
    GlobalPlannerParams params;
    params.smooth_path = smooth;
    GlobalPlanner planner(params);
    GlobalPlan plan;
    PlanRequest request{{9.0, 1.0, core::kPi}, {1.0, 1.0, core::kPi}, &loop.costs, &loop.lanes, {}};
    ASSERT_EQ(planner.plan(request, plan), PlanStatus::ok);
    expect_never_against_lane(loop, plan);
    EXPECT_GT(path_length(plan), 20.0) << "smooth " << smooth;  // round the block
    bool visited_top = false;
    for (const auto& pose : plan.poses) {
      visited_top = visited_top || pose.y > 8.0;
    }
    EXPECT_TRUE(visited_top);
  }
  // Without the lane mask the same query goes straight.
  GlobalPlanner planner;
  GlobalPlan plan;
  PlanRequest request{{9.0, 1.0, 0.0}, {1.0, 1.0, 0.0}, &loop.costs, nullptr, {}};
  ASSERT_EQ(planner.plan(request, plan), PlanStatus::ok);
  EXPECT_LT(path_length(plan), 8.5);
}

TEST(GlobalPlanner, SmoothingNeverCutsThroughHigherCost) {
  auto costs = free_costmap(120, 80, 0.05);
  add_box(costs, 2.0, 0.0, 2.4, 2.8);
  add_box(costs, 3.6, 1.2, 4.0, 4.0);
  test::inflate(costs, 0.3, 0.9);
  GlobalPlannerParams params;
  GlobalPlanner planner(params);
  GlobalPlan plan;
  PlanRequest request{{0.5, 0.5, 0.0}, {5.5, 0.5, 0.0}, &costs, nullptr, {}};
  ASSERT_EQ(planner.plan(request, plan), PlanStatus::ok);
  int grid_max = 0;
  for (const auto cell : plan.grid_path) {
    grid_max = std::max(grid_max, static_cast<int>(costs[cell]));
  }
  ASSERT_LT(grid_max, params.lethal_cost);
  for (const auto& pose : plan.poses) {
    const auto cost = costs.value_at(pose.position());
    ASSERT_TRUE(cost.has_value());
    EXPECT_LE(static_cast<int>(*cost), grid_max) << pose.x << ", " << pose.y;
  }
  // Smoothing shortens the staircase but keeps to the corridor of the grid path.
  GlobalPlannerParams raw = params;
  raw.smooth_path = false;
  GlobalPlanner raw_planner(raw);
  GlobalPlan raw_plan;
  ASSERT_EQ(raw_planner.plan(request, raw_plan), PlanStatus::ok);
  EXPECT_LE(path_length(plan), path_length(raw_plan) + 1e-9);
  // Poses about one cell apart (the exact start and goal replace their cells' centres).
  for (std::size_t i = 2; i + 1 < plan.poses.size(); ++i) {
    EXPECT_LE(core::distance(plan.poses[i - 1].position(), plan.poses[i].position()),
              0.05 * std::sqrt(2.0) + 1e-9);
  }
}

core::Region make_region(double x0, double y0, double x1, double y1, double margin) {
  const std::vector<core::Vec2> pts{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  return core::Region{"narrow", core::ConvexPolygon::from_points(pts).value(), margin, {}};
}

TEST(GlobalPlanner, RegionOnTheRouteYieldsAStopPointOutsideItsInflationRegion) {
  auto costs = free_costmap(200, 40, 0.05);  // 10 m x 2 m corridor
  const core::Region region = make_region(4.0, 0.0, 6.0, 2.0, 0.5);
  const std::vector<RegionView> views{{&region, false}};
  GlobalPlannerParams params;
  GlobalPlanner planner(params);
  GlobalPlan plan;
  PlanRequest request{{0.5, 1.0, 0.0}, {9.5, 1.0, 0.0}, &costs, nullptr, views};
  ASSERT_EQ(planner.plan(request, plan), PlanStatus::ok);
  ASSERT_EQ(plan.region_stops.size(), 1U);
  const RegionStop& stop = plan.region_stops.front();
  EXPECT_FALSE(stop.at_wait_point);
  EXPECT_LT(stop.stop_index, stop.entry_index);
  EXPECT_LT(stop.entry_index, stop.exit_index);
  EXPECT_LT(stop.exit_index, plan.poses.size());
  EXPECT_FALSE(region.in_inflation_region(stop.stop_pose.position()));
  EXPECT_GE(region.hull.signed_distance(stop.stop_pose.position()),
            region.margin_m + params.region_stop_distance_m - 1e-9);
  EXPECT_LT(region.hull.signed_distance(stop.stop_pose.position()),
            region.margin_m + params.region_stop_distance_m + 0.06);  // as close as allowed
  for (std::size_t k = 0; k < stop.entry_index; ++k) {
    EXPECT_FALSE(region.in_inflation_region(plan.poses[k].position()));
  }
  EXPECT_TRUE(region.in_inflation_region(plan.poses[stop.entry_index].position()));

  // Held: no stop.
  const std::vector<RegionView> held{{&region, true}};
  request.regions = held;
  ASSERT_EQ(planner.plan(request, plan), PlanStatus::ok);
  EXPECT_TRUE(plan.region_stops.empty());
}

TEST(GlobalPlanner, RegionStopUsesTheNearestWaitPoint) {
  auto costs = free_costmap(200, 60, 0.05);
  core::Region region = make_region(4.0, 0.0, 6.0, 3.0, 0.4);
  region.wait_points = {{1.0, 2.5}, {3.0, 2.8}, {8.0, 2.8}};
  const std::vector<RegionView> views{{&region, false}};
  GlobalPlanner planner;
  GlobalPlan plan;
  PlanRequest request{{0.5, 1.0, 0.0}, {9.5, 1.0, 0.0}, &costs, nullptr, views};
  ASSERT_EQ(planner.plan(request, plan), PlanStatus::ok);
  ASSERT_EQ(plan.region_stops.size(), 1U);
  EXPECT_TRUE(plan.region_stops[0].at_wait_point);
  EXPECT_DOUBLE_EQ(plan.region_stops[0].stop_pose.x, 3.0);
  EXPECT_DOUBLE_EQ(plan.region_stops[0].stop_pose.y, 2.8);
}

// A wait point another robot stands on is not chosen: the next one is, and with every one
// taken the robot waits beside its path (a plan on the static map, which shows no robots, sent
// the robot to an occupied wait point and it stopped short of it, in the region's mouth).
TEST(GlobalPlanner, AWaitPointAnotherRobotStandsOnIsNotChosen) {
  auto costs = free_costmap(200, 60, 0.05);
  core::Region region = make_region(4.0, 0.0, 6.0, 3.0, 0.4);
  region.wait_points = {{1.0, 2.5}, {3.0, 2.8}, {8.0, 2.8}};
  const std::vector<RegionView> views{{&region, false}};
  GlobalPlannerParams params;
  params.wait_offset_m = 0.7;
  GlobalPlanner planner(params);
  GlobalPlan plan;
  PlanRequest request{{0.5, 1.0, 0.0}, {9.5, 1.0, 0.0}, &costs, nullptr, views};
  const std::vector<Occupant> one{{{3.1, 2.7}, 0.65}};
  request.occupants = one;
  ASSERT_EQ(planner.plan(request, plan), PlanStatus::ok);
  ASSERT_EQ(plan.region_stops.size(), 1U);
  EXPECT_TRUE(plan.region_stops[0].at_wait_point);
  EXPECT_DOUBLE_EQ(plan.region_stops[0].stop_pose.x, 1.0);
  EXPECT_DOUBLE_EQ(plan.region_stops[0].stop_pose.y, 2.5);

  const std::vector<Occupant> both{{{3.1, 2.7}, 0.65}, {{1.0, 2.4}, 0.65}};
  request.occupants = both;
  ASSERT_EQ(planner.plan(request, plan), PlanStatus::ok);
  ASSERT_EQ(plan.region_stops.size(), 1U);
  const core::Vec2 spot = plan.region_stops[0].stop_pose.position();
  for (const Occupant& o : both) {
    EXPECT_GE(core::distance(spot, o.position), o.clearance_m);
  }
  EXPECT_FALSE(region.in_inflation_region(spot));
}

TEST(GlobalPlanner, APlanLeavingTheRegionsMarginHasNoStop) {
  // Just out of the region (x 4..6, margin 0.4) on its way to the left, the robot re-plans
  // from inside the margin: no ticket for a region it is leaving. Turned back towards the
  // region from the same spot, it stops as before.
  auto costs = free_costmap(200, 60, 0.05);
  const core::Region region = make_region(4.0, 0.0, 6.0, 3.0, 0.4);
  const std::vector<RegionView> views{{&region, false}};
  GlobalPlanner planner;
  GlobalPlan plan;
  PlanRequest leaving{{3.8, 1.5, 3.14159}, {0.5, 1.5, 3.14159}, &costs, nullptr, views};
  ASSERT_EQ(planner.plan(leaving, plan), PlanStatus::ok);
  EXPECT_TRUE(region.in_inflation_region(plan.poses.front().position()));
  EXPECT_TRUE(plan.region_stops.empty());

  // Released while its centre was still just inside: out, not a wait inside.
  PlanRequest released{{4.05, 1.5, 3.14159}, {0.5, 1.5, 3.14159}, &costs, nullptr, views};
  ASSERT_EQ(planner.plan(released, plan), PlanStatus::ok);
  EXPECT_TRUE(plan.region_stops.empty());

  PlanRequest entering{{3.8, 1.5, 0.0}, {9.5, 1.5, 0.0}, &costs, nullptr, views};
  ASSERT_EQ(planner.plan(entering, plan), PlanStatus::ok);
  EXPECT_EQ(plan.region_stops.size(), 1U);
}

TEST(GlobalPlanner, AWaitPointReachedOnlyAcrossTheRegionIsNotUsed) {
  // The wait point nearest the entry, (5, 1), lies in an alcove under the region walled off
  // from the approach: reached only across the region (a junction's alcove of another arm).
  // The robot waits at the farther one on its own side.
  auto costs = free_costmap(200, 120, 0.05);  // 10 m x 6 m
  test::add_box(costs, 3.4, 0.0, 3.6, 2.0);
  core::Region region = make_region(4.0, 2.0, 6.0, 4.0, 0.4);
  region.wait_points = {{5.0, 1.0}, {2.0, 5.0}};
  const std::vector<RegionView> views{{&region, false}};
  GlobalPlanner planner;
  GlobalPlan plan;
  PlanRequest request{{0.5, 3.0, 0.0}, {9.5, 3.0, 0.0}, &costs, nullptr, views};
  ASSERT_EQ(planner.plan(request, plan), PlanStatus::ok);
  ASSERT_EQ(plan.region_stops.size(), 1U);
  const RegionStop& stop = plan.region_stops.front();
  ASSERT_TRUE(stop.at_wait_point);
  EXPECT_DOUBLE_EQ(stop.stop_pose.x, 2.0);
  EXPECT_DOUBLE_EQ(stop.stop_pose.y, 5.0);

  // Without the wall the alcove is reached from the approach: the nearer one is used.
  auto open = free_costmap(200, 120, 0.05);
  request.costs = &open;
  ASSERT_EQ(planner.plan(request, plan), PlanStatus::ok);
  ASSERT_EQ(plan.region_stops.size(), 1U);
  EXPECT_DOUBLE_EQ(plan.region_stops.front().stop_pose.x, 5.0);
}

TEST(GlobalPlanner, WithoutWaitPointsTheRobotWaitsBesideItsPathNotInTheMouth) {
  // A 6 m wide hall before a corridor region: the stop target moves a body width off the
  // path's axis, so the robot coming out of the region along that axis finds it free.
  auto costs = free_costmap(200, 120, 0.05);  // 10 m x 6 m
  test::add_box(costs, 4.0, 0.0, 6.0, 2.4);   // corridor walls: the region is y 2.5..3.5
  test::add_box(costs, 4.0, 3.6, 6.0, 6.0);
  const core::Region region = make_region(4.0, 2.5, 6.0, 3.5, 0.4);
  const std::vector<RegionView> views{{&region, false}};
  GlobalPlannerParams params;
  params.wait_offset_m = 0.7;
  GlobalPlanner planner(params);
  GlobalPlan plan;
  PlanRequest request{{0.5, 3.0, 0.0}, {9.5, 3.0, 0.0}, &costs, nullptr, views};
  ASSERT_EQ(planner.plan(request, plan), PlanStatus::ok);
  ASSERT_EQ(plan.region_stops.size(), 1U);
  const RegionStop& stop = plan.region_stops.front();
  EXPECT_TRUE(stop.at_wait_point);  // off the path: re-plans from there once granted
  const core::Vec2 spot = stop.stop_pose.position();
  EXPECT_GE(std::abs(spot.y - 3.0), 0.7 - 1e-9) << spot.x << ", " << spot.y;
  EXPECT_GE(region.hull.signed_distance(spot), region.margin_m + params.region_stop_distance_m);
  EXPECT_LT(*costs.value_at(spot), params.lethal_cost);
  // Facing the entry.
  const core::Vec2 entry = plan.poses[stop.entry_index].position();
  EXPECT_NEAR(stop.stop_pose.yaw, std::atan2(entry.y - spot.y, entry.x - spot.x), 1e-9);

  // Walls on both sides of the approach too: no room beside the path, it stops on the axis.
  auto narrow = free_costmap(200, 120, 0.05);
  test::add_box(narrow, 0.0, 0.0, 6.0, 2.4);
  test::add_box(narrow, 0.0, 3.6, 6.0, 6.0);
  request.costs = &narrow;
  ASSERT_EQ(planner.plan(request, plan), PlanStatus::ok);
  ASSERT_EQ(plan.region_stops.size(), 1U);
  EXPECT_FALSE(plan.region_stops.front().at_wait_point);
  EXPECT_NEAR(plan.region_stops.front().stop_pose.y, 3.0, 0.06);
}

TEST(GlobalPlanner, AvoidPolicyPlansRoundAnUnheldRegion) {
  auto costs = free_costmap(200, 100, 0.05);  // 10 m x 5 m
  const core::Region region = make_region(4.0, 0.0, 6.0, 2.5, 0.5);
  const std::vector<RegionView> views{{&region, false}};
  GlobalPlannerParams params;
  params.region_policy = RegionPolicy::avoid;
  GlobalPlanner planner(params);
  GlobalPlan plan;
  PlanRequest request{{0.5, 1.0, 0.0}, {9.5, 1.0, 0.0}, &costs, nullptr, views};
  ASSERT_EQ(planner.plan(request, plan), PlanStatus::ok);
  EXPECT_TRUE(plan.region_stops.empty());
  for (const auto& pose : plan.poses) {
    EXPECT_FALSE(region.in_inflation_region(pose.position())) << pose.x << ", " << pose.y;
  }
  // A goal inside the avoided region is blocked; once held, it is reachable.
  request.goal = {5.0, 1.0, 0.0};
  EXPECT_EQ(planner.plan(request, plan), PlanStatus::goal_blocked);
  const std::vector<RegionView> held{{&region, true}};
  request.regions = held;
  EXPECT_EQ(planner.plan(request, plan), PlanStatus::ok);
}

TEST(GlobalPlannerFailures, ReportsWhy) {
  auto costs = free_costmap(50, 50, 0.1);
  GlobalPlanner planner;
  GlobalPlan plan;
  PlanRequest request{{0.5, 0.5, 0.0}, {4.5, 4.5, 0.0}, &costs, nullptr, {}};
  request.goal = {7.0, 1.0, 0.0};
  EXPECT_EQ(planner.plan(request, plan), PlanStatus::goal_outside_map);
  request.goal = {4.5, 4.5, 0.0};
  request.start = {-1.0, 0.5, 0.0};
  EXPECT_EQ(planner.plan(request, plan), PlanStatus::start_outside_map);
  request.start = {std::nan(""), 0.5, 0.0};
  EXPECT_EQ(planner.plan(request, plan), PlanStatus::invalid_input);
  request.start = {0.5, 0.5, 0.0};
  costs.at({45, 45}) = core::kLethalCost;
  EXPECT_EQ(planner.plan(request, plan), PlanStatus::goal_blocked);
  costs.at({45, 45}) = core::kFreeCost;
  add_box(costs, 2.0, 0.0, 2.1, 5.0);  // a wall across the map
  EXPECT_EQ(planner.plan(request, plan), PlanStatus::no_path);
  EXPECT_TRUE(plan.poses.empty());
  EXPECT_GT(plan.expanded, 0U);
  // Unknown cells: traversable only when allowed.
  for (int y = 0; y < 50; ++y) {
    costs.at({20, y}) = core::kUnknownCost;
  }
  EXPECT_EQ(planner.plan(request, plan), PlanStatus::ok);
  GlobalPlannerParams strict;
  strict.allow_unknown = false;
  planner.set_params(strict);
  EXPECT_EQ(planner.plan(request, plan), PlanStatus::no_path);
  core::Grid<std::uint16_t> small_lanes(free_costmap(10, 10, 0.1).geometry(), core::kNoLane);
  request.lanes = &small_lanes;
  EXPECT_EQ(planner.plan(request, plan), PlanStatus::invalid_input);
  EXPECT_FALSE(to_string(PlanStatus::no_path).empty());
}

TEST(GlobalPlanner, NoAllocationPerQueryAfterWarmUp) {
  OneWayLoop loop;
  const core::Region region = make_region(8.5, 4.0, 9.8, 6.0, 0.3);
  const std::vector<RegionView> views{{&region, false}};
  GlobalPlanner planner;
  GlobalPlan plan;
  PlanRequest request{{9.0, 1.0, 0.0}, {1.0, 1.0, 0.0}, &loop.costs, &loop.lanes, views};
  ASSERT_EQ(planner.plan(request, plan), PlanStatus::ok);  // warm-up
  ASSERT_EQ(plan.region_stops.size(), 1U);
  const std::uint64_t before = test_support::allocations_on_this_thread();
  for (int i = 0; i < 3; ++i) {
    ASSERT_EQ(planner.plan(request, plan), PlanStatus::ok);
  }
  EXPECT_EQ(test_support::allocations_on_this_thread(), before);
}

}  // namespace
}  // namespace amr::planning

namespace amr::planning {
namespace {

using test::add_box;
using test::free_costmap;
using test::inflate;

// Another robot stands on the goal: a lethal disc there, inflated as the fleet layer does.
TEST(GlobalPlannerGoalTolerance, ABlockedGoalIsPlannedToTheNearestFreeCellOnTheNearSide) {
  auto costs = free_costmap(200, 100, 0.05);  // 10 m x 5 m
  add_box(costs, 7.7, 2.2, 8.3, 2.8);         // the other robot at (8, 2.5)
  inflate(costs, 0.35, 1.0);
  GlobalPlannerParams params;
  params.goal_tolerance_m = 1.0;
  GlobalPlanner planner(params);
  GlobalPlan plan;
  const PlanRequest request{{1.0, 2.5, 0.0}, {8.0, 2.5, 1.0}, &costs, nullptr, {}};
  ASSERT_EQ(planner.plan(request, plan), PlanStatus::ok);
  EXPECT_TRUE(plan.goal_substituted);
  const core::Pose2 end = plan.poses.back();
  const double d = core::distance(end.position(), request.goal.position());
  EXPECT_LE(d, 1.0);
  EXPECT_GT(d, 0.3 + 0.35 - 0.05);  // outside the disc and its inscribed band
  EXPECT_LT(end.x, 8.0);            // on the side the robot comes from
  EXPECT_DOUBLE_EQ(end.yaw, request.goal.yaw);
  const auto cell = costs.geometry().world_to_cell(end.position());
  ASSERT_TRUE(cell);
  EXPECT_LT(costs.at(*cell), params.lethal_cost);

  // Without a tolerance, or when the obstacle is bigger than it, the goal stays blocked.
  params.goal_tolerance_m = 0.0;
  planner.set_params(params);
  EXPECT_EQ(planner.plan(request, plan), PlanStatus::goal_blocked);
  EXPECT_TRUE(plan.poses.empty());
  params.goal_tolerance_m = 0.5;
  planner.set_params(params);
  EXPECT_EQ(planner.plan(request, plan), PlanStatus::goal_blocked);

  // A free goal is planned to exactly, and says so.
  params.goal_tolerance_m = 1.0;
  planner.set_params(params);
  const PlanRequest free_goal{{1.0, 2.5, 0.0}, {5.0, 2.5, 0.0}, &costs, nullptr, {}};
  ASSERT_EQ(planner.plan(free_goal, plan), PlanStatus::ok);
  EXPECT_FALSE(plan.goal_substituted);
  EXPECT_DOUBLE_EQ(plan.poses.back().x, 5.0);
}

}  // namespace
}  // namespace amr::planning
