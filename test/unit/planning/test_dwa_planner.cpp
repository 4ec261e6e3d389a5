#include "amr/planning/dwa_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "amr/core/angles.hpp"
#include "amr/core/cost_values.hpp"
#include "amr/planning/global_planner.hpp"
#include "amr/test_support/alloc_counter.hpp"
#include "test_costmaps.hpp"

namespace amr::planning {
namespace {

using test::add_box;
using test::free_costmap;

constexpr double kRadius = 0.3;

std::vector<core::Pose2> straight_path(core::Vec2 a, core::Pose2 goal, double spacing = 0.05) {
  const double length = core::distance(a, goal.position());
  const int n = std::max(1, static_cast<int>(std::ceil(length / spacing)));
  const double yaw = std::atan2(goal.y - a.y, goal.x - a.x);
  std::vector<core::Pose2> path;
  for (int i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / n;
    path.push_back({a.x + t * (goal.x - a.x), a.y + t * (goal.y - a.y), yaw});
  }
  path.push_back(goal);
  return path;
}

/// Exact unicycle motion over dt at constant (v, w).
core::Pose2 integrate(const core::Pose2& p, core::Twist2 u, double dt) {
  if (std::abs(u.w) < 1e-9) {
    return {p.x + u.v * dt * std::cos(p.yaw), p.y + u.v * dt * std::sin(p.yaw), p.yaw};
  }
  const double yaw = p.yaw + u.w * dt;
  return {p.x + u.v / u.w * (std::sin(yaw) - std::sin(p.yaw)),
          p.y - u.v / u.w * (std::cos(yaw) - std::cos(p.yaw)), core::normalize_angle(yaw)};
}

double distance_to_nearest_lethal(const core::Grid<std::uint8_t>& costs, core::Vec2 p) {
  double best = 1e9;
  for (int y = 0; y < costs.height(); ++y) {
    for (int x = 0; x < costs.width(); ++x) {
      if (costs.at({x, y}) == core::kLethalCost) {
        best = std::min(best, core::distance(costs.geometry().cell_center({x, y}), p));
      }
    }
  }
  return best;
}

struct DriveLog {
  core::Pose2 pose{};
  core::Twist2 velocity{};
  DwaResult last{};
  int cycles = 0;
  bool reached = false;
  double min_clearance_m = 1e9;
};

/// Closed loop: DWA command -> perfect velocity tracking -> unicycle. Checks every command
/// against every velocity and acceleration limit.
DriveLog drive(DwaPlanner& planner, const core::Grid<std::uint8_t>& costs,
               const std::vector<core::Pose2>& path, core::Pose2 start, int max_cycles,
               bool track_clearance = false) {
  DriveLog log;
  log.pose = start;
  const config::DwaConfig& p = planner.params();
  const double dt = 1.0 / p.controller_frequency;
  for (; log.cycles < max_cycles; ++log.cycles) {
    const DwaInput input{log.pose, log.velocity, &costs, path};
    log.last = planner.compute(input);
    const core::Twist2 cmd = log.last.cmd;
    EXPECT_LE(cmd.v, p.max_vel_x + 1e-12);
    EXPECT_GE(cmd.v, p.min_vel_x - 1e-12);
    EXPECT_LE(std::abs(cmd.w), p.max_vel_theta + 1e-12);
    EXPECT_TRUE(respects_acceleration(log.velocity.v, cmd.v, dt, planner.linear_limits()))
        << "v " << log.velocity.v << " -> " << cmd.v << " at cycle " << log.cycles;
    EXPECT_TRUE(respects_acceleration(log.velocity.w, cmd.w, dt, planner.angular_limits()))
        << "w " << log.velocity.w << " -> " << cmd.w << " at cycle " << log.cycles;
    if (log.last.status == DwaStatus::goal_reached) {
      log.reached = true;
      break;
    }
    log.velocity = cmd;
    log.pose = integrate(log.pose, cmd, dt);
    if (track_clearance) {
      log.min_clearance_m =
          std::min(log.min_clearance_m, distance_to_nearest_lethal(costs, log.pose.position()));
    }
  }
  return log;
}

TEST(DynamicWindow, ReachableVelocitiesWithinOnePeriod) {
  const AxisLimits l{-0.3, 1.0, 2.0, 4.0};
  VelocityRange r = dynamic_window(0.5, 0.1, l);
  EXPECT_NEAR(r.lo, 0.1, 1e-12);  // braking at 4 m/s^2
  EXPECT_NEAR(r.hi, 0.7, 1e-12);  // speeding up at 2 m/s^2
  r = dynamic_window(0.2, 0.1, l);
  EXPECT_NEAR(r.lo, -0.2 * (0.1 - 0.05) * 10.0 * 1.0, 1e-12);  // brake 0.05 s, reverse 0.05 s
  r = dynamic_window(0.95, 0.1, l);
  EXPECT_NEAR(r.hi, 1.0, 1e-12);    // capped by max
  r = dynamic_window(2.0, 0.1, l);  // above max after a reload: brake as hard as allowed
  EXPECT_NEAR(r.lo, 1.6, 1e-12);
  EXPECT_NEAR(r.hi, 1.6, 1e-12);
  EXPECT_NEAR(r.nearest_zero(), 1.6, 1e-12);
  EXPECT_TRUE(respects_acceleration(0.5, 0.1, 0.1, l));
  EXPECT_FALSE(respects_acceleration(0.5, 0.05, 0.1, l));
  EXPECT_FALSE(respects_acceleration(0.5, 0.75, 0.1, l));
}

TEST(DwaPlanner, ReachesAGoalInFreeSpace) {
  const auto costs = free_costmap(200, 200, 0.05);
  const core::Pose2 goal{8.0, 6.0, core::kPi / 2};
  const auto path = straight_path({1.0, 1.0}, goal);
  DwaPlanner planner(config::DwaConfig{}, kRadius);
  const DriveLog log = drive(planner, costs, path, {1.0, 1.0, 0.0}, 600);
  ASSERT_TRUE(log.reached) << describe(log.last) << " at " << log.pose.x << ", " << log.pose.y;
  EXPECT_LE(core::distance(log.pose.position(), goal.position()),
            planner.params().xy_goal_tolerance);
  EXPECT_LE(std::abs(core::shortest_angular_distance(log.pose.yaw, goal.yaw)),
            planner.params().yaw_goal_tolerance);
  EXPECT_LT(log.cycles, 400);
}

TEST(DwaPlanner, RespectsTighterLimitsAndReverseMotion) {
  const auto costs = free_costmap(200, 200, 0.05);
  config::DwaConfig p;
  p.max_vel_x = 0.35;
  p.min_vel_x = -0.1;
  p.acc_lim_x = 0.6;
  p.decel_lim_x = 0.9;
  p.max_vel_theta = 0.7;
  p.acc_lim_theta = 1.5;
  p.decel_lim_theta = 2.0;
  p.vx_samples = 11;
  p.vth_samples = 15;
  const core::Pose2 goal{3.0, 7.0, 0.0};
  const auto path = straight_path({6.0, 3.0}, goal);
  DwaPlanner planner(p, kRadius);
  const DriveLog log = drive(planner, costs, path, {6.0, 3.0, 0.0}, 900);
  EXPECT_TRUE(log.reached) << describe(log.last);
}

TEST(DwaPlanner, KeepsClearanceWhileFollowingAGlobalPlan) {
  auto costs = free_costmap(200, 200, 0.05);
  add_box(costs, 3.0, 0.0, 3.6, 5.5);
  add_box(costs, 6.0, 4.0, 6.6, 10.0);
  test::inflate(costs, kRadius, 1.0);
  GlobalPlanner global;
  GlobalPlan plan;
  const PlanRequest request{{1.0, 1.0, 0.0}, {9.0, 1.5, 0.0}, &costs, nullptr, {}};
  ASSERT_EQ(global.plan(request, plan), PlanStatus::ok);
  DwaPlanner planner(config::DwaConfig{}, kRadius);
  const DriveLog log = drive(planner, costs, plan.poses, request.start, 1500, true);
  ASSERT_TRUE(log.reached) << describe(log.last) << " at " << log.pose.x << ", " << log.pose.y;
  // The footprint never touches an obstacle cell (half a cell for the cell's extent).
  EXPECT_GE(log.min_clearance_m, kRadius + 0.025);
}

TEST(DwaPlanner, StopsBeforeALethalCellThatAppearsAhead) {
  auto costs = free_costmap(200, 80, 0.05);  // 10 m x 4 m corridor
  const auto path = straight_path({0.5, 2.0}, {9.5, 2.0, 0.0});
  DwaPlanner planner(config::DwaConfig{}, kRadius);
  DriveLog log = drive(planner, costs, path, {0.5, 2.0, 0.0}, 30);
  ASSERT_GT(log.velocity.v, 0.3) << "cruising before the obstacle appears";
  const double wall_x = log.pose.x + 0.9;
  add_box(costs, wall_x, 0.0, wall_x + 0.2, 4.0);
  const DriveLog after = drive(planner, costs, path, log.pose, 40);
  EXPECT_EQ(after.last.status, DwaStatus::no_admissible_trajectory);
  EXPECT_EQ(after.last.cmd.v, 0.0);
  EXPECT_LT(after.pose.x + kRadius, wall_x - 0.025);
  EXPECT_NE(describe(after.last).find("admissible"), std::string::npos);
  EXPECT_GT(after.last.rejected_for(Rejection::unreachable) +
                after.last.rejected_for(Rejection::collision),
            0U);
}

TEST(DwaPlanner, RotatesInPlaceToTheGoalYaw) {
  const auto costs = free_costmap(100, 100, 0.05);
  const core::Pose2 goal{2.5, 2.5, 1.5};
  const std::vector<core::Pose2> path{{2.4, 2.5, 0.0}, goal};
  DwaPlanner planner(config::DwaConfig{}, kRadius);
  const DriveLog log = drive(planner, costs, path, {2.45, 2.5, 0.0}, 100);
  ASSERT_TRUE(log.reached) << describe(log.last);
  EXPECT_LT(core::distance(log.pose.position(), {2.45, 2.5}), 0.05);
}

TEST(DwaPlannerFailures, ReportsWhy) {
  const auto costs = free_costmap(50, 50, 0.1);
  DwaPlanner planner(config::DwaConfig{}, kRadius);
  const std::vector<core::Pose2> path{{1.0, 1.0, 0.0}, {4.0, 1.0, 0.0}};
  DwaInput input{{1.0, 1.0, 0.0}, {}, nullptr, path};
  EXPECT_EQ(planner.compute(input).status, DwaStatus::invalid_input);
  input.costs = &costs;
  input.pose.x = std::nan("");
  EXPECT_EQ(planner.compute(input).status, DwaStatus::invalid_input);
  input.pose = {-3.0, 1.0, 0.0};
  EXPECT_EQ(planner.compute(input).status, DwaStatus::pose_outside_costmap);
  input.pose = {1.0, 1.0, 0.0};
  const std::vector<core::Pose2> outside{{20.0, 20.0, 0.0}};
  input.path = outside;
  EXPECT_EQ(planner.compute(input).status, DwaStatus::empty_path);
  // Boxed in: everything collides; the command brakes within the deceleration limit.
  auto boxed = free_costmap(50, 50, 0.1);
  add_box(boxed, 0.0, 0.0, 5.0, 0.6);
  add_box(boxed, 0.0, 1.4, 5.0, 5.0);
  add_box(boxed, 0.0, 0.0, 0.6, 5.0);
  add_box(boxed, 1.4, 0.0, 5.0, 5.0);
  input.costs = &boxed;
  input.path = path;
  input.velocity = {0.4, 0.5};
  const DwaResult r = planner.compute(input);
  EXPECT_EQ(r.status, DwaStatus::no_admissible_trajectory);
  EXPECT_EQ(r.rejected_for(Rejection::collision), r.evaluated);
  EXPECT_EQ(r.main_rejection(), Rejection::collision);
  EXPECT_NEAR(r.cmd.v, 0.15, 1e-12);  // 0.4 - 2.5 m/s^2 * 0.1 s
  EXPECT_NEAR(r.cmd.w, 0.18, 1e-12);  // 0.5 - 3.2 rad/s^2 * 0.1 s
  EXPECT_NE(describe(r).find("collide"), std::string::npos);
}

TEST(DwaPlanner, PicksUpNewParametersAtTheNextCycle) {
  const auto costs = free_costmap(200, 200, 0.05);
  const auto path = straight_path({1.0, 5.0}, {9.0, 5.0, 0.0});
  DwaPlanner planner(config::DwaConfig{}, kRadius);
  DriveLog log = drive(planner, costs, path, {1.0, 5.0, 0.0}, 15);
  ASSERT_GT(log.velocity.v, 0.45);
  config::DwaConfig slow;
  slow.max_vel_x = 0.2;
  planner.set_params(slow);
  // Braking from 0.5 to 0.2 takes two cycles at 2.5 m/s^2; after that the new cap holds.
  DwaInput input{log.pose, log.velocity, &costs, path};
  for (int i = 0; i < 5; ++i) {
    const DwaResult r = planner.compute(input);
    EXPECT_TRUE(respects_acceleration(input.velocity.v, r.cmd.v, 0.1, planner.linear_limits()));
    if (i >= 2) {
      EXPECT_LE(r.cmd.v, 0.2 + 1e-12);
    }
    input.velocity = r.cmd;
    input.pose = integrate(input.pose, r.cmd, 0.1);
  }
}

TEST(DwaPlanner, NoAllocationPerCycleAfterWarmUp) {
  auto costs = free_costmap(200, 200, 0.05);
  add_box(costs, 6.0, 4.0, 6.5, 6.0);
  test::inflate(costs, kRadius, 0.8);
  const auto path = straight_path({2.0, 5.0}, {9.0, 5.0, 0.0});
  DwaPlanner planner(config::DwaConfig{}, kRadius);
  DwaInput input{{2.0, 5.0, 0.0}, {0.3, 0.0}, &costs, path};
  ASSERT_EQ(planner.compute(input).status, DwaStatus::ok);  // warm-up
  const std::uint64_t before = test_support::allocations_on_this_thread();
  for (int i = 0; i < 5; ++i) {
    const DwaResult r = planner.compute(input);
    ASSERT_EQ(r.status, DwaStatus::ok);
    input.velocity = r.cmd;
  }
  EXPECT_EQ(test_support::allocations_on_this_thread(), before);
}

// A lidar mark just inside the footprint, none on its ring: the robot is trapped all the same
// and gets out. Before, no rollout was admissible (not even a turn): every one was a collision
// from its first step, and the robot waited for the recovery's back-up.
TEST(DwaPlanner, EscapesFromAMarkInsideItsFootprintWithNoneOnItsRing) {
  constexpr double kPadded = 0.35;
  auto costs = free_costmap(120, 120, 0.05);
  add_box(costs, 3.26, 2.96, 3.29, 2.99);  // one cell, 0.28 m ahead of the robot's centre
  test::inflate(costs, kPadded, 0.55);
  const core::Pose2 start{3.0, 3.0, 0.0};
  ASSERT_GE(costs.at(*costs.geometry().world_to_cell(start.position())), core::kInscribedCost);
  const auto path = straight_path({3.0, 3.0}, {0.5, 3.0, core::kPi});
  DwaPlanner planner(config::DwaConfig{}, kPadded);
  const DriveLog log = drive(planner, costs, path, start, 400);
  EXPECT_TRUE(log.reached) << describe(log.last) << " at " << log.pose.x << ", " << log.pose.y;
}

// At the mouth of a passage a little wider than the robot (0.9 m, footprint 0.35 m), reached
// at an angle close to the corner, every arc from the current heading clips the corner and
// the critics keep the robot facing the plan: before the turn to a free heading it stood there
// turning a few degrees for minutes (fleet suite, corridor scenarios). It must get in.
TEST(DwaPlanner, EntersANarrowPassageReachedAtAnAngleNextToItsCorner) {
  constexpr double kPadded = 0.35;
  auto costs = free_costmap(200, 160, 0.05);  // 10 m x 8 m: a wall block with a corridor
  add_box(costs, 2.0, 0.0, 6.0, 3.55);
  add_box(costs, 2.0, 4.45, 6.0, 8.0);
  test::inflate(costs, kPadded, 0.55);
  const core::Pose2 start{6.25, 3.80, 2.45};  // facing the corridor's far wall, by its corner
  GlobalPlanner global;
  GlobalPlan plan;
  const PlanRequest request{start, {1.0, 4.0, core::kPi}, &costs, nullptr, {}};
  ASSERT_EQ(global.plan(request, plan), PlanStatus::ok);
  DwaPlanner planner(config::DwaConfig{}, kPadded);
  const DriveLog log = drive(planner, costs, plan.poses, start, 600, true);
  EXPECT_TRUE(log.reached) << describe(log.last) << " at " << log.pose.x << ", " << log.pose.y
                           << ", " << log.pose.yaw;
  EXPECT_GE(log.min_clearance_m, kPadded);
}

}  // namespace
}  // namespace amr::planning
