#include <gtest/gtest.h>

#include "amr/traffic/region_arbiter.hpp"
#include "arbiter_fixture.hpp"

namespace amr::traffic {
namespace {

using testing::release;
using testing::reserve;
using testing::three_regions;

class ArbiterDenialTest : public ::testing::Test {
 protected:
  core::SimClock clock_;
  RegionArbiter arbiter_{ArbiterConfig{}, three_regions(), clock_};

  /// Handles `t`, expects a single denial with `reason`, and that nothing changed.
  void expect_denied(const Ticket& t, ReplyReason reason) {
    const auto before = arbiter_.region_states();
    const auto version = arbiter_.version();
    const auto replies = arbiter_.handle(t);
    ASSERT_EQ(replies.size(), 1U);
    EXPECT_EQ(replies[0].status, ReplyStatus::denied);
    EXPECT_EQ(replies[0].reason, reason) << to_string(replies[0].reason);
    EXPECT_FALSE(replies[0].detail.empty());
    EXPECT_EQ(replies[0].seq, t.seq);
    EXPECT_EQ(arbiter_.region_states(), before);
    EXPECT_EQ(arbiter_.version(), version);
  }
};

TEST_F(ArbiterDenialTest, UnknownRegion) {
  expect_denied(reserve("r1", {"nowhere"}, 1), ReplyReason::unknown_region);
  expect_denied(reserve("r1", {"a", "nowhere"}, 1), ReplyReason::unknown_region);
  // The denied ticket did not consume seq 1.
  EXPECT_EQ(arbiter_.handle(reserve("r1", {"a"}, 1))[0].status, ReplyStatus::granted);
}

TEST_F(ArbiterDenialTest, DuplicateTicket) {
  ASSERT_EQ(arbiter_.handle(reserve("r1", {"a"}, 5))[0].status, ReplyStatus::granted);
  expect_denied(reserve("r1", {"a"}, 5), ReplyReason::duplicate);
  ASSERT_EQ(arbiter_.handle(release("r1", {"a"}, 6))[0].status, ReplyStatus::released);
  expect_denied(release("r1", {"a"}, 6), ReplyReason::duplicate);
}

TEST_F(ArbiterDenialTest, StaleSeqAndStaleSession) {
  ASSERT_EQ(arbiter_.handle(reserve("r1", {"a"}, 5, 0, 7))[0].status, ReplyStatus::granted);
  expect_denied(release("r1", {"a"}, 4, 7), ReplyReason::stale_seq);
  expect_denied(release("r1", {"a"}, 99, 6), ReplyReason::stale_seq);
  // A newer session (the robot restarted) starts its own seq count.
  EXPECT_EQ(arbiter_.handle(release("r1", {"a"}, 1, 8))[0].status, ReplyStatus::released);
}

TEST_F(ArbiterDenialTest, ReleaseOfRegionNotHeld) {
  ASSERT_EQ(arbiter_.handle(reserve("r1", {"a"}, 1))[0].status, ReplyStatus::granted);
  expect_denied(release("r2", {"a"}, 1), ReplyReason::not_holder);
  expect_denied(release("r1", {"a", "b"}, 2), ReplyReason::not_holder);
  EXPECT_EQ(arbiter_.holder_of("a"), "r1");
}

TEST_F(ArbiterDenialTest, MalformedTickets) {
  expect_denied(reserve("", {"a"}, 1), ReplyReason::invalid_ticket);
  expect_denied(reserve("r1", {}, 1), ReplyReason::invalid_ticket);
  expect_denied(reserve("r1", {"a", "a"}, 1), ReplyReason::invalid_ticket);
}

TEST_F(ArbiterDenialTest, OperatorReleaseOfUnknownOrFreeRegionFails) {
  const auto unknown = arbiter_.operator_release("nowhere");
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().code, core::ErrorCode::not_found);
  const auto free = arbiter_.operator_release("a");
  ASSERT_FALSE(free.ok());
  EXPECT_EQ(free.error().code, core::ErrorCode::state_error);
}

}  // namespace
}  // namespace amr::traffic
