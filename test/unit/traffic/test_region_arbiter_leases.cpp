#include <gtest/gtest.h>

#include "amr/traffic/region_arbiter.hpp"
#include "arbiter_fixture.hpp"

namespace amr::traffic {
namespace {

using testing::release;
using testing::reserve;
using testing::three_regions;

// Region "a" is [0, 2] x [0, 2] with a 0.5 m margin.
class ArbiterLeaseTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(arbiter_.handle(reserve("holder", {"a"}, 1))[0].status, ReplyStatus::granted);
    ASSERT_EQ(arbiter_.handle(reserve("waiter", {"a"}, 1))[0].status, ReplyStatus::queued);
  }
  core::SimClock clock_;
  RegionArbiter arbiter_{ArbiterConfig{}, three_regions(), clock_};
};

TEST_F(ArbiterLeaseTest, LostHolderInsideKeepsTheRegion) {
  (void)arbiter_.update_robot_position("holder", {1.0, 1.0});
  const auto replies = arbiter_.set_robot_alive("holder", false);
  EXPECT_TRUE(replies.empty());
  EXPECT_EQ(arbiter_.holder_of("a"), "holder");
  const auto s = arbiter_.region_states()[0];
  EXPECT_TRUE(s.holder_lost);
  EXPECT_EQ(s.queue, std::vector<std::string>{"waiter"});
}

TEST_F(ArbiterLeaseTest, LostHolderWithinTheMarginKeepsTheRegion) {
  (void)arbiter_.update_robot_position("holder", {2.4, 1.0});  // 0.4 m outside the hull
  EXPECT_TRUE(arbiter_.set_robot_alive("holder", false).empty());
  EXPECT_EQ(arbiter_.holder_of("a"), "holder");
}

TEST_F(ArbiterLeaseTest, LostHolderWithUnknownPositionKeepsTheRegion) {
  EXPECT_TRUE(arbiter_.set_robot_alive("holder", false).empty());
  EXPECT_EQ(arbiter_.holder_of("a"), "holder");
}

TEST_F(ArbiterLeaseTest, LostHolderOutsideTheInflationRegionIsReleased) {
  (void)arbiter_.update_robot_position("holder", {2.6, 1.0});
  const auto replies = arbiter_.set_robot_alive("holder", false);
  ASSERT_EQ(replies.size(), 2U);
  EXPECT_EQ(replies[0].robot_id, "holder");
  EXPECT_EQ(replies[0].status, ReplyStatus::released);
  EXPECT_EQ(replies[0].reason, ReplyReason::lost_outside);
  EXPECT_EQ(replies[1].robot_id, "waiter");
  EXPECT_EQ(replies[1].status, ReplyStatus::granted);
  EXPECT_EQ(arbiter_.holder_of("a"), "waiter");
}

TEST_F(ArbiterLeaseTest, LostHolderComesBackAndReleases) {
  (void)arbiter_.update_robot_position("holder", {1.0, 1.0});
  (void)arbiter_.set_robot_alive("holder", false);
  EXPECT_TRUE(arbiter_.set_robot_alive("holder", true).empty());
  EXPECT_FALSE(arbiter_.region_states()[0].holder_lost);
  EXPECT_EQ(arbiter_.holder_of("a"), "holder");
  const auto replies = arbiter_.handle(release("holder", {"a"}, 2));
  EXPECT_EQ(arbiter_.holder_of("a"), "waiter");
  ASSERT_EQ(replies.size(), 2U);
}

TEST_F(ArbiterLeaseTest, TicketFromALostRobotRevivesIt) {
  (void)arbiter_.set_robot_alive("holder", false);
  (void)arbiter_.handle(release("holder", {"a"}, 2));
  EXPECT_TRUE(arbiter_.is_alive("holder"));
  EXPECT_EQ(arbiter_.holder_of("a"), "waiter");
}

TEST_F(ArbiterLeaseTest, OperatorReleaseHandsOnALostRobotsRegion) {
  (void)arbiter_.update_robot_position("holder", {1.0, 1.0});
  (void)arbiter_.set_robot_alive("holder", false);
  const auto replies = arbiter_.operator_release("a");
  ASSERT_TRUE(replies.ok());
  ASSERT_EQ(replies->size(), 2U);
  EXPECT_EQ((*replies)[0].robot_id, "holder");
  EXPECT_EQ((*replies)[0].reason, ReplyReason::operator_release);
  EXPECT_EQ((*replies)[1].robot_id, "waiter");
  EXPECT_EQ((*replies)[1].status, ReplyStatus::granted);
}

TEST_F(ArbiterLeaseTest, PositionReportedAfterLossOutsideReleases) {
  (void)arbiter_.update_robot_position("holder", {1.0, 1.0});
  (void)arbiter_.set_robot_alive("holder", false);
  EXPECT_TRUE(arbiter_.update_robot_position("holder", {1.5, 1.0}).empty());
  const auto replies = arbiter_.update_robot_position("holder", {5.0, 1.0});
  ASSERT_EQ(replies.size(), 2U);
  EXPECT_EQ(arbiter_.holder_of("a"), "waiter");
}

TEST_F(ArbiterLeaseTest, LostWaiterIsSkippedAndDoesNotBlock) {
  (void)arbiter_.handle(reserve("third", {"a"}, 1));
  (void)arbiter_.set_robot_alive("waiter", false);
  (void)arbiter_.handle(release("holder", {"a"}, 2));
  EXPECT_EQ(arbiter_.holder_of("a"), "third");
  // The lost waiter keeps its place in the queue for when it returns.
  EXPECT_EQ(arbiter_.region_states()[0].queue, std::vector<std::string>{"waiter"});
  (void)arbiter_.set_robot_alive("waiter", true);
  (void)arbiter_.handle(release("third", {"a"}, 2));
  EXPECT_EQ(arbiter_.holder_of("a"), "waiter");
}

TEST_F(ArbiterLeaseTest, RegionRemovedOnReloadReleasesHolderAndDeniesWaiters) {
  auto regions = three_regions();
  regions.erase(regions.begin());  // drop "a"
  const auto replies = arbiter_.set_regions(regions);
  ASSERT_EQ(replies.size(), 2U);
  EXPECT_EQ(replies[0].robot_id, "holder");
  EXPECT_EQ(replies[0].status, ReplyStatus::released);
  EXPECT_EQ(replies[0].reason, ReplyReason::region_removed);
  EXPECT_EQ(replies[1].robot_id, "waiter");
  EXPECT_EQ(replies[1].status, ReplyStatus::denied);
  EXPECT_FALSE(arbiter_.holder_of("a"));
  EXPECT_EQ(arbiter_.region_states().size(), 2U);
}

}  // namespace
}  // namespace amr::traffic
