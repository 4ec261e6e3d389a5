// Playing a scenario plan to a robot in another process: goals, acknowledgements, dwells and
// failures, driven by status samples as amrd publishes them.
#include <gtest/gtest.h>

#include "amr/sim/goal_sequencer.hpp"

namespace amr::sim {
namespace {

PlanStep go(double x, double y) {
  PlanStep s;
  s.goal = {x, y, 0.0};
  return s;
}

PlanStep dwell(double seconds) {
  PlanStep s;
  s.kind = PlanStep::Kind::dwell;
  s.dwell_s = seconds;
  return s;
}

comm::RobotStatusSample status(std::uint64_t goal_seq, bool done, std::uint32_t failed = 0,
                               std::string result = "accepted") {
  comm::RobotStatusSample s;
  s.robot_id = "amr_a";
  s.goal_seq = goal_seq;
  s.goal_result = std::move(result);
  s.mission_done = done;
  s.failed_steps = failed;
  return s;
}

TEST(GoalSequencer, SendsEachGoalWaitsForItsMissionAndDwellsBetween) {
  GoalSequencer q("amr_a", {go(5, 1), dwell(3.0), go(1, 1)});
  // An idle robot that has never had a goal: the first goal goes out at once.
  const auto idle = status(0, true);
  auto g = q.poll(0.0, idle);
  ASSERT_TRUE(g);
  EXPECT_EQ(g->robot_id, "amr_a");
  EXPECT_EQ(g->seq, 1U);
  EXPECT_DOUBLE_EQ(g->goal.x, 5.0);
  // The old "mission done" of no goal does not end the step: only a status echoing seq 1.
  EXPECT_FALSE(q.poll(0.5, idle));
  EXPECT_FALSE(q.poll(1.0, status(1, false)));
  EXPECT_EQ(q.step(), 0U);
  EXPECT_FALSE(q.dwelling());
  // Reached: the dwell starts; nothing is sent while it lasts.
  EXPECT_FALSE(q.poll(10.0, status(1, true)));
  EXPECT_TRUE(q.dwelling());
  EXPECT_EQ(q.step(), 1U);
  EXPECT_FALSE(q.poll(12.9, status(1, true)));
  EXPECT_TRUE(q.dwelling());
  // The dwell ends after 3 s, and the next goal goes out in the same poll.
  g = q.poll(13.0, status(1, true));
  ASSERT_TRUE(g);
  EXPECT_EQ(g->seq, 2U);
  EXPECT_DOUBLE_EQ(g->goal.x, 1.0);
  EXPECT_FALSE(q.dwelling());
  EXPECT_FALSE(q.done());
  EXPECT_FALSE(q.poll(14.0, status(2, false)));
  EXPECT_FALSE(q.poll(20.0, status(2, true)));
  EXPECT_TRUE(q.done());
  EXPECT_EQ(q.failed_steps(), 0U);
  EXPECT_FALSE(q.poll(21.0, status(2, true)));
}

TEST(GoalSequencer, ResendsAGoalNobodyAcknowledgedButNotOneThatWasAccepted) {
  GoalSequencer q("amr_a", {go(5, 1)}, 2.0);
  ASSERT_TRUE(q.poll(0.0, std::nullopt));
  EXPECT_FALSE(q.poll(1.9, std::nullopt));
  auto again = q.poll(2.0, std::nullopt);  // sent before the robot's reader matched
  ASSERT_TRUE(again);
  EXPECT_EQ(again->seq, 1U);  // the same goal, not a new one
  EXPECT_FALSE(q.poll(3.0, status(1, false)));
  EXPECT_FALSE(q.poll(9.0, status(1, false)));  // driving for long is no reason to resend
}

TEST(GoalSequencer, ARejectedOrFailedGoalCountsAsAFailedStepAndThePlanGoesOn) {
  GoalSequencer q("amr_a", {go(99, 99), go(5, 1), go(1, 1)});
  ASSERT_TRUE(q.poll(0.0, std::nullopt));
  auto rejected = status(1, true, 0, "rejected");
  rejected.goal_reason = "goal.x: outside the map";
  auto g = q.poll(0.5, rejected);
  ASSERT_TRUE(g);
  EXPECT_EQ(g->seq, 2U);
  EXPECT_EQ(q.failed_steps(), 1U);
  EXPECT_NE(q.last_failure().find("outside the map"), std::string::npos);
  // Accepted with the robot's failure counter at 4: a done mission at 5 failed this step.
  EXPECT_FALSE(q.poll(1.0, status(2, false, 4)));
  auto failed = status(2, true, 5);
  failed.last_problem = "no path";
  g = q.poll(30.0, failed);
  ASSERT_TRUE(g);
  EXPECT_EQ(g->seq, 3U);
  EXPECT_EQ(q.failed_steps(), 2U);
  EXPECT_NE(q.last_failure().find("no path"), std::string::npos);
  EXPECT_FALSE(q.poll(31.0, status(3, false, 5)));
  EXPECT_FALSE(q.poll(40.0, status(3, true, 5)));
  EXPECT_TRUE(q.done());
  EXPECT_EQ(q.failed_steps(), 2U);
}

TEST(GoalSequencer, AnEmptyPlanIsDoneAndAPlanOfDwellsSendsNothing) {
  GoalSequencer empty("amr_a", {});
  EXPECT_TRUE(empty.done());
  EXPECT_FALSE(empty.poll(0.0, std::nullopt));
  GoalSequencer waits("amr_a", {dwell(1.0), dwell(2.0)});
  EXPECT_FALSE(waits.poll(0.0, std::nullopt));
  EXPECT_TRUE(waits.dwelling());
  EXPECT_FALSE(waits.poll(1.0, std::nullopt));
  EXPECT_EQ(waits.step(), 1U);
  EXPECT_FALSE(waits.poll(3.0, std::nullopt));
  EXPECT_TRUE(waits.done());
}

}  // namespace
}  // namespace amr::sim
