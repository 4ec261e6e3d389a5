#include "amr/planning/recovery.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "amr/core/cost_values.hpp"
#include "amr/test_support/alloc_counter.hpp"
#include "test_costmaps.hpp"

namespace amr::planning {
namespace {

config::PlannerConfig::Recovery params() {
  config::PlannerConfig::Recovery p;
  p.max_tries = 3;
  p.rotate_angle_rad = 1.0;
  p.rotate_speed_rad_s = 0.5;
  p.backup_distance_m = 0.2;
  p.backup_speed_m_s = 0.1;
  p.wait_s = 2.0;
  return p;
}

/// Drives the supervisor's own recovery commands with a unicycle at 10 Hz until it asks for a
/// replan; returns the decision that asked.
NavDecision run_step_in(RecoverySupervisor& s, NavTick& tick, RecoveryStep expected,
                        NavState state) {
  NavDecision d;
  for (int i = 0; i < 400; ++i) {
    tick.time_s += 0.1;
    d = s.update(tick);
    if (d.request_replan) {
      return d;
    }
    EXPECT_EQ(d.state, state);
    EXPECT_EQ(d.step, expected);
    EXPECT_FALSE(d.use_dwa);
    tick.pose.yaw += d.cmd.w * 0.1;
    tick.pose.x += d.cmd.v * 0.1 * std::cos(tick.pose.yaw);
  }
  ADD_FAILURE() << "recovery step never finished";
  return d;
}

NavDecision run_step(RecoverySupervisor& s, NavTick& tick, RecoveryStep expected) {
  return run_step_in(s, tick, expected, NavState::recovering);
}

TEST(RecoverySupervisor, BlockedPathReplansAndResumes) {
  RecoverySupervisor s(params());
  NavTick tick;
  EXPECT_EQ(s.update(tick).state, NavState::following);
  tick.path_blocked = true;
  NavDecision d = s.update(tick);
  EXPECT_TRUE(d.request_replan);
  EXPECT_EQ(d.state, NavState::replanning);
  EXPECT_FALSE(d.use_dwa);
  EXPECT_EQ(d.cmd, core::Twist2{});
  tick.path_blocked = false;
  d = s.update(tick);  // the planner has not answered yet
  EXPECT_FALSE(d.request_replan);
  EXPECT_EQ(d.state, NavState::replanning);
  tick.replan = PlanStatus::ok;
  d = s.update(tick);
  EXPECT_EQ(d.state, NavState::following);
  EXPECT_TRUE(d.use_dwa);
  EXPECT_EQ(d.tries, 0);
}

TEST(RecoverySupervisor, RotatesBacksUpWaitsThenWaitsInsteadOfGivingUp) {
  RecoverySupervisor s(params());
  NavTick tick;
  tick.dwa = DwaStatus::no_admissible_trajectory;
  ASSERT_TRUE(s.update(tick).request_replan);
  tick.replan = PlanStatus::no_path;
  const RecoveryStep order[] = {RecoveryStep::rotate, RecoveryStep::back_up, RecoveryStep::wait};
  for (int k = 0; k < 3; ++k) {
    NavDecision d = s.update(tick);  // replan failed: next recovery step
    ASSERT_EQ(d.state, NavState::recovering) << k;
    EXPECT_EQ(d.tries, k + 1);
    const double t0 = tick.time_s;
    const core::Pose2 p0 = tick.pose;
    tick.replan.reset();
    d = run_step(s, tick, order[k]);
    EXPECT_EQ(d.state, NavState::replanning);
    if (order[k] == RecoveryStep::rotate) {
      EXPECT_GE(std::abs(tick.pose.yaw - p0.yaw), 1.0 - 0.06);
    } else if (order[k] == RecoveryStep::back_up) {
      EXPECT_LE(tick.pose.x - p0.x, -0.2 + 1e-9);
    } else {
      EXPECT_GE(tick.time_s - t0, 2.0 - 1e-9);
    }
    tick.replan = PlanStatus::no_path;
  }
  // Every try used up: the robot does not give up (a blocked route is temporary in a fleet),
  // it waits, re-planning after each wait, with a back-up every third step.
  std::vector<RecoveryStep> waits;
  for (int k = 0; k < 6; ++k) {
    NavDecision d = s.update(tick);
    ASSERT_EQ(d.state, NavState::waiting) << k;
    EXPECT_EQ(d.tries, 3);
    tick.replan.reset();
    waits.push_back(d.step);
    d = run_step_in(s, tick, d.step, NavState::waiting);
    EXPECT_EQ(d.state, NavState::replanning);
    tick.replan = PlanStatus::no_path;
  }
  EXPECT_EQ(waits, (std::vector<RecoveryStep>{RecoveryStep::wait, RecoveryStep::wait,
                                              RecoveryStep::back_up, RecoveryStep::wait,
                                              RecoveryStep::wait, RecoveryStep::rotate}));
  // A plan that works ends the waiting.
  tick.replan = PlanStatus::ok;
  EXPECT_EQ(s.update(tick).state, NavState::following);
}

TEST(RecoverySupervisor, AnUnreachableGoalFailsAtOnce) {
  RecoverySupervisor s(params());
  NavTick tick;
  tick.path_blocked = true;
  ASSERT_TRUE(s.update(tick).request_replan);
  tick.replan = PlanStatus::no_path;
  tick.goal_unreachable = true;
  const NavDecision d = s.update(tick);
  EXPECT_EQ(d.state, NavState::failed);
  EXPECT_EQ(d.fail, FailReason::unreachable);
  EXPECT_EQ(d.cmd, core::Twist2{});
  tick.goal_unreachable = false;
  EXPECT_EQ(s.update(tick).state, NavState::failed);  // stays until reset
  s.reset();
  EXPECT_EQ(s.update(NavTick{}).state, NavState::following);
}

TEST(RecoverySupervisor, TheDeadlineFailsTheGoalEvenWhileWaiting) {
  RecoverySupervisor s(params());
  NavTick tick;
  tick.path_blocked = true;
  s.update(tick);
  tick.replan = PlanStatus::no_path;
  ASSERT_EQ(s.update(tick).state, NavState::recovering);
  tick.replan.reset();
  tick.deadline_passed = true;
  const NavDecision d = s.update(tick);
  EXPECT_EQ(d.state, NavState::failed);
  EXPECT_EQ(d.fail, FailReason::deadline);
}

TEST(RecoverySupervisor, NoProgressStartsARecoveryStep) {
  // A robot "driving" at 0.01 rad/s on the spot: the DWA says ok, the path is clear, and it
  // goes nowhere. After the allowance (10 s) recovery starts.
  config::PlannerConfig::ProgressChecker progress;
  progress.required_movement_radius_m = 0.5;
  progress.movement_time_allowance_s = 10.0;
  RecoverySupervisor s(params(), progress);
  NavTick tick;
  NavDecision d;
  for (int i = 0; i <= 100; ++i) {
    tick.time_s = 0.1 * i;
    tick.pose.yaw += 0.001;
    d = s.update(tick);
    ASSERT_EQ(d.state, NavState::following) << tick.time_s;
  }
  tick.time_s = 10.2;
  d = s.update(tick);
  EXPECT_TRUE(d.stuck);
  EXPECT_EQ(d.state, NavState::recovering);
  EXPECT_EQ(s.stuck_count(), 1U);
}

TEST(RecoverySupervisor, ProgressOrHoldingIsNotStuck) {
  RecoverySupervisor s(params());
  NavTick tick;
  for (int i = 0; i <= 400; ++i) {  // 40 s
    tick.time_s = 0.1 * i;
    tick.pose.x += 0.02;  // 0.2 m/s: 0.5 m every 2.5 s
    ASSERT_EQ(s.update(tick).state, NavState::following) << tick.time_s;
  }
  tick.holding = true;  // waiting before a region for 60 s
  for (int i = 0; i <= 600; ++i) {
    tick.time_s += 0.1;
    ASSERT_EQ(s.update(tick).state, NavState::following) << tick.time_s;
  }
  EXPECT_EQ(s.stuck_count(), 0U);
}

TEST(RecoverySupervisor, RotatesTowardsThePreferredHeading) {
  for (const double preferred : {-0.6, 0.6}) {
    RecoverySupervisor s(params());
    NavTick tick;
    tick.path_blocked = true;
    s.update(tick);
    tick.replan = PlanStatus::no_path;
    tick.preferred_yaw = preferred;
    NavDecision d = s.update(tick);
    ASSERT_EQ(d.step, RecoveryStep::rotate);
    tick.replan.reset();
    d = s.update(tick);
    EXPECT_GT(d.cmd.w * preferred, 0.0) << preferred;
    // It stops once it faces the heading, short of the step's full angle (1.0 rad).
    d = run_step(s, tick, RecoveryStep::rotate);
    EXPECT_NEAR(tick.pose.yaw, preferred, 0.06);
  }
}

TEST(RecoverySupervisor, AFreshPlanTheDwaCannotFollowCountsAsATry) {
  RecoverySupervisor s(params());
  NavTick tick;
  tick.dwa = DwaStatus::no_admissible_trajectory;
  ASSERT_TRUE(s.update(tick).request_replan);
  tick.replan = PlanStatus::ok;
  ASSERT_EQ(s.update(tick).state, NavState::following);
  tick.replan.reset();
  const NavDecision d = s.update(tick);  // still stuck, no progress
  EXPECT_EQ(d.state, NavState::recovering);
  EXPECT_EQ(d.tries, 1);
}

TEST(RecoverySupervisor, ProgressResetsTheTries) {
  RecoverySupervisor s(params(), 0.5);
  NavTick tick;
  tick.path_blocked = true;
  s.update(tick);
  tick.replan = PlanStatus::no_path;
  s.update(tick);
  tick.replan.reset();
  tick.path_blocked = false;
  run_step(s, tick, RecoveryStep::rotate);
  tick.replan = PlanStatus::ok;
  ASSERT_EQ(s.update(tick).state, NavState::following);
  tick.replan.reset();
  EXPECT_EQ(s.tries(), 1);
  for (int i = 0; i < 10; ++i) {
    tick.pose.x += 0.1;
    s.update(tick);
  }
  EXPECT_EQ(s.tries(), 0);
}

TEST(RecoverySupervisor, BackUpStopsWhenTheRearIsBlocked) {
  RecoverySupervisor s(params());
  NavTick tick;
  tick.path_blocked = true;
  s.update(tick);
  tick.replan = PlanStatus::no_path;
  s.update(tick);
  tick.replan.reset();
  run_step(s, tick, RecoveryStep::rotate);
  tick.replan = PlanStatus::no_path;
  ASSERT_EQ(s.update(tick).step, RecoveryStep::back_up);
  tick.replan.reset();
  tick.rear_blocked = true;
  tick.time_s += 0.1;
  const NavDecision d = s.update(tick);
  EXPECT_TRUE(d.request_replan);
  EXPECT_EQ(d.cmd, core::Twist2{});
}

TEST(PathBlocked, ChecksOnlyTheLookahead) {
  auto costs = test::free_costmap(100, 20, 0.1);
  std::vector<core::Pose2> path;
  for (int i = 0; i < 90; ++i) {
    path.push_back({0.5 + 0.1 * i, 1.0, 0.0});
  }
  EXPECT_FALSE(path_blocked(costs, path, 0, 3.0));
  test::add_box(costs, 5.0, 0.0, 5.2, 2.0);
  EXPECT_FALSE(path_blocked(costs, path, 0, 3.0));  // 4.5 m ahead
  EXPECT_TRUE(path_blocked(costs, path, 20, 3.0));
  EXPECT_FALSE(path_blocked(costs, path, 60, 3.0));  // already past it
  const std::uint64_t before = test_support::allocations_on_this_thread();
  EXPECT_TRUE(path_blocked(costs, path, 0, 10.0));
  EXPECT_EQ(test_support::allocations_on_this_thread(), before);
}

}  // namespace
}  // namespace amr::planning
