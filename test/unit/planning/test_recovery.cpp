#include "amr/planning/recovery.hpp"

#include <gtest/gtest.h>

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
NavDecision run_step(RecoverySupervisor& s, NavTick& tick, RecoveryStep expected) {
  NavDecision d;
  for (int i = 0; i < 400; ++i) {
    tick.time_s += 0.1;
    d = s.update(tick);
    if (d.request_replan) {
      return d;
    }
    EXPECT_EQ(d.state, NavState::recovering);
    EXPECT_EQ(d.step, expected);
    EXPECT_FALSE(d.use_dwa);
    tick.pose.yaw += d.cmd.w * 0.1;
    tick.pose.x += d.cmd.v * 0.1 * std::cos(tick.pose.yaw);
  }
  ADD_FAILURE() << "recovery step never finished";
  return d;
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

TEST(RecoverySupervisor, RotatesBacksUpWaitsThenReportsFailure) {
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
  const NavDecision d = s.update(tick);
  EXPECT_EQ(d.state, NavState::failed);
  EXPECT_EQ(d.cmd, core::Twist2{});
  EXPECT_EQ(s.update(tick).state, NavState::failed);  // stays until reset
  s.reset();
  EXPECT_EQ(s.update(NavTick{}).state, NavState::following);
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
