#include "amr/traffic/region_arbiter.hpp"

#include <gtest/gtest.h>

#include "arbiter_fixture.hpp"

namespace amr::traffic {
namespace {

using testing::release;
using testing::reserve;
using testing::three_regions;

class RegionArbiterTest : public ::testing::Test {
 protected:
  core::SimClock clock_;
  RegionArbiter arbiter_{ArbiterConfig{}, three_regions(), clock_};

  void advance_s(double s) { clock_.advance(core::from_seconds(s)); }
};

TEST_F(RegionArbiterTest, FreeRegionIsGrantedAndReleased) {
  auto replies = arbiter_.handle(reserve("r1", {"a"}, 1));
  ASSERT_EQ(replies.size(), 1U);
  EXPECT_EQ(replies[0].status, ReplyStatus::granted);
  EXPECT_EQ(replies[0].robot_id, "r1");
  EXPECT_EQ(replies[0].seq, 1U);
  EXPECT_EQ(arbiter_.holder_of("a"), "r1");

  replies = arbiter_.handle(release("r1", {"a"}, 2));
  ASSERT_EQ(replies.size(), 1U);
  EXPECT_EQ(replies[0].status, ReplyStatus::released);
  EXPECT_FALSE(arbiter_.holder_of("a"));
}

TEST_F(RegionArbiterTest, ReassertOfHeldRegionIsGrantedAgain) {
  ASSERT_EQ(arbiter_.handle(reserve("r1", {"a"}, 1))[0].status, ReplyStatus::granted);
  const auto replies = arbiter_.handle(reserve("r1", {"a"}, 2));
  ASSERT_EQ(replies.size(), 1U);
  EXPECT_EQ(replies[0].status, ReplyStatus::granted);
  EXPECT_EQ(arbiter_.holder_of("a"), "r1");
}

TEST_F(RegionArbiterTest, ContestedRequestIsQueuedWithPlaceAndHandedOverOnRelease) {
  ASSERT_EQ(arbiter_.handle(reserve("r1", {"a"}, 1))[0].status, ReplyStatus::granted);
  auto q2 = arbiter_.handle(reserve("r2", {"a"}, 1));
  ASSERT_EQ(q2.size(), 1U);
  EXPECT_EQ(q2[0].status, ReplyStatus::queued);
  EXPECT_EQ(q2[0].queue_place, 1U);
  EXPECT_NE(q2[0].detail.find("held by r1"), std::string::npos) << q2[0].detail;
  advance_s(1.0);
  auto q3 = arbiter_.handle(reserve("r3", {"a"}, 1));
  ASSERT_EQ(q3.size(), 1U);
  EXPECT_EQ(q3[0].queue_place, 2U);

  const auto replies = arbiter_.handle(release("r1", {"a"}, 2));
  ASSERT_EQ(replies.size(), 3U);
  EXPECT_EQ(replies[0].status, ReplyStatus::released);
  EXPECT_EQ(replies[1].status, ReplyStatus::granted);
  EXPECT_EQ(replies[1].robot_id, "r2");
  EXPECT_EQ(replies[2].status, ReplyStatus::queued);  // r3 moved up
  EXPECT_EQ(replies[2].robot_id, "r3");
  EXPECT_EQ(replies[2].queue_place, 1U);
  EXPECT_EQ(arbiter_.holder_of("a"), "r2");
}

TEST_F(RegionArbiterTest, HigherPriorityIsServedFirst) {
  ASSERT_EQ(arbiter_.handle(reserve("holder", {"a"}, 1))[0].status, ReplyStatus::granted);
  (void)arbiter_.handle(reserve("low", {"a"}, 1, 1));
  advance_s(0.5);
  const auto high = arbiter_.handle(reserve("high", {"a"}, 1, 5));
  EXPECT_EQ(high[0].queue_place, 1U);
  const auto states = arbiter_.region_states();
  ASSERT_EQ(states[0].queue, (std::vector<std::string>{"high", "low"}));

  const auto replies = arbiter_.handle(release("holder", {"a"}, 2));
  EXPECT_EQ(arbiter_.holder_of("a"), "high");
  ASSERT_GE(replies.size(), 2U);
  EXPECT_EQ(replies[1].robot_id, "high");
}

TEST_F(RegionArbiterTest, EqualPriorityIsServedInRequestOrder) {
  (void)arbiter_.handle(reserve("holder", {"a"}, 1));
  (void)arbiter_.handle(reserve("first", {"a"}, 1, 2));
  advance_s(0.1);
  (void)arbiter_.handle(reserve("second", {"a"}, 1, 2));
  (void)arbiter_.handle(release("holder", {"a"}, 2));
  EXPECT_EQ(arbiter_.holder_of("a"), "first");
}

TEST_F(RegionArbiterTest, AgeingLetsAnOldLowPriorityRequestOvertake) {
  // ageing 0.1 / s: a priority gap of 1 is made up after 10 s of waiting.
  (void)arbiter_.handle(reserve("holder", {"a"}, 1));
  (void)arbiter_.handle(reserve("old_low", {"a"}, 1, 0));
  advance_s(11.0);
  (void)arbiter_.handle(reserve("new_high", {"a"}, 1, 1));
  EXPECT_EQ(arbiter_.region_states()[0].queue, (std::vector<std::string>{"old_low", "new_high"}));
  (void)arbiter_.handle(release("holder", {"a"}, 2));
  EXPECT_EQ(arbiter_.holder_of("a"), "old_low");
}

TEST_F(RegionArbiterTest, WithinTheAgeingWindowPriorityStillWins) {
  (void)arbiter_.handle(reserve("holder", {"a"}, 1));
  (void)arbiter_.handle(reserve("old_low", {"a"}, 1, 0));
  advance_s(9.0);
  (void)arbiter_.handle(reserve("new_high", {"a"}, 1, 1));
  (void)arbiter_.handle(release("holder", {"a"}, 2));
  EXPECT_EQ(arbiter_.holder_of("a"), "new_high");
}

TEST_F(RegionArbiterTest, ResentRequestKeepsItsAge) {
  (void)arbiter_.handle(reserve("holder", {"a"}, 1));
  (void)arbiter_.handle(reserve("old", {"a"}, 1, 0));
  advance_s(5.0);
  (void)arbiter_.handle(reserve("young", {"a"}, 1, 0));
  advance_s(5.0);
  const auto again = arbiter_.handle(reserve("old", {"a"}, 2, 0));  // retry
  EXPECT_EQ(again[0].status, ReplyStatus::queued);
  EXPECT_EQ(again[0].queue_place, 1U);
  (void)arbiter_.handle(release("holder", {"a"}, 2));
  EXPECT_EQ(arbiter_.holder_of("a"), "old");
}

TEST_F(RegionArbiterTest, MultiRegionRequestIsAllOrNothing) {
  ASSERT_EQ(arbiter_.handle(reserve("r1", {"b"}, 1))[0].status, ReplyStatus::granted);
  const auto q = arbiter_.handle(reserve("r2", {"a", "b"}, 1));
  ASSERT_EQ(q.size(), 1U);
  EXPECT_EQ(q[0].status, ReplyStatus::queued);
  EXPECT_FALSE(arbiter_.holder_of("a")) << "a must not be taken while b is not available";

  const auto replies = arbiter_.handle(release("r1", {"b"}, 2));
  ASSERT_EQ(replies.size(), 2U);
  EXPECT_EQ(replies[1].status, ReplyStatus::granted);
  EXPECT_EQ(replies[1].region_ids, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(arbiter_.holder_of("a"), "r2");
  EXPECT_EQ(arbiter_.holder_of("b"), "r2");
}

TEST_F(RegionArbiterTest, WaitingMultiRegionRequestIsNotStarvedBySingleRegionOnes) {
  (void)arbiter_.handle(reserve("r1", {"b"}, 1));
  (void)arbiter_.handle(reserve("multi", {"a", "b"}, 1, 5));
  // "a" is free, but a lower-ranked request for it must not overtake "multi".
  const auto small = arbiter_.handle(reserve("small", {"a"}, 1, 0));
  EXPECT_EQ(small[0].status, ReplyStatus::queued);
  EXPECT_FALSE(arbiter_.holder_of("a"));
  (void)arbiter_.handle(release("r1", {"b"}, 2));
  EXPECT_EQ(arbiter_.holder_of("a"), "multi");
}

TEST_F(RegionArbiterTest, MultiRegionGrantWhenAllFree) {
  const auto g = arbiter_.handle(reserve("r1", {"a", "c"}, 1));
  EXPECT_EQ(g[0].status, ReplyStatus::granted);
  EXPECT_EQ(arbiter_.holder_of("a"), "r1");
  EXPECT_EQ(arbiter_.holder_of("c"), "r1");
  EXPECT_FALSE(arbiter_.holder_of("b"));
}

TEST_F(RegionArbiterTest, ReleaseWhileQueuedCancelsTheRequest) {
  (void)arbiter_.handle(reserve("r1", {"a"}, 1));
  (void)arbiter_.handle(reserve("r2", {"a"}, 1));
  const auto r = arbiter_.handle(release("r2", {"a"}, 2));
  ASSERT_EQ(r.size(), 1U);
  EXPECT_EQ(r[0].status, ReplyStatus::released);
  EXPECT_TRUE(arbiter_.region_states()[0].queue.empty());
  (void)arbiter_.handle(release("r1", {"a"}, 2));
  EXPECT_FALSE(arbiter_.holder_of("a"));
}

}  // namespace
}  // namespace amr::traffic
