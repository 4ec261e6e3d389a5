// The arbiter's contention window (requests that arrive nearly together are decided by
// priority) and the client's request ahead of the inflation region (waiting at a stop target).
#include <gtest/gtest.h>

#include "amr/traffic/region_arbiter.hpp"
#include "amr/traffic/region_client.hpp"
#include "arbiter_fixture.hpp"

namespace amr::traffic {
namespace {

using std::chrono::milliseconds;
using testing::kInMargin;
using testing::kInside;
using testing::release;
using testing::reply_to;
using testing::reserve;
using testing::three_regions;

ArbiterConfig with_window(double s) {
  ArbiterConfig c;
  c.contention_window_s = s;
  return c;
}

TEST(ContentionWindow, NearlySimultaneousRequestsAreDecidedByPriority) {
  core::SimClock clock;
  RegionArbiter arbiter(with_window(0.5), three_regions(), clock);
  // The low-priority robot asks first: without a window it would get the region at once.
  auto low = arbiter.handle(reserve("low", {"a"}, 1, 1));
  ASSERT_EQ(low.size(), 1U);
  EXPECT_EQ(low[0].status, ReplyStatus::queued);
  EXPECT_NE(low[0].detail.find("contention window"), std::string::npos) << low[0].detail;
  clock.advance(milliseconds(200));
  auto high = arbiter.handle(reserve("high", {"a"}, 1, 5));
  ASSERT_FALSE(high.empty());
  EXPECT_EQ(high[0].status, ReplyStatus::queued);
  EXPECT_FALSE(arbiter.holder_of("a"));
  EXPECT_TRUE(arbiter.tick().empty()) << "the window has not passed yet";

  clock.advance(milliseconds(300));  // 0.5 s after the first request
  const auto granted = arbiter.tick();
  ASSERT_FALSE(granted.empty());
  EXPECT_EQ(granted[0].status, ReplyStatus::granted);
  EXPECT_EQ(granted[0].robot_id, "high");
  EXPECT_EQ(arbiter.holder_of("a"), "high");

  const auto handover = arbiter.handle(release("high", {"a"}, 2));
  ASSERT_GE(handover.size(), 2U);
  EXPECT_EQ(handover[1].robot_id, "low");
  EXPECT_EQ(handover[1].status, ReplyStatus::granted);
}

TEST(ContentionWindow, ZeroWindowIsFirstComeFirstServed) {
  core::SimClock clock;
  RegionArbiter arbiter(with_window(0.0), three_regions(), clock);
  EXPECT_EQ(arbiter.handle(reserve("low", {"a"}, 1, 1))[0].status, ReplyStatus::granted);
  EXPECT_EQ(arbiter.handle(reserve("high", {"a"}, 1, 5))[0].status, ReplyStatus::queued);
  EXPECT_TRUE(arbiter.tick().empty());
  EXPECT_EQ(arbiter.holder_of("a"), "low");
}

TEST(ContentionWindow, ALoneRequestWaitsOnlyTheWindow) {
  core::SimClock clock;
  RegionArbiter arbiter(with_window(0.5), three_regions(), clock);
  EXPECT_EQ(arbiter.handle(reserve("r1", {"b"}, 1))[0].status, ReplyStatus::queued);
  clock.advance(milliseconds(499));
  EXPECT_TRUE(arbiter.tick().empty());
  clock.advance(milliseconds(1));
  const auto replies = arbiter.tick();
  ASSERT_EQ(replies.size(), 1U);
  EXPECT_EQ(replies[0].status, ReplyStatus::granted);
  EXPECT_EQ(arbiter.holder_of("b"), "r1");
}

constexpr core::Vec2 kWaitPoint{-2.0, 1.0};  // outside "a" and its 0.5 m margin

TEST(RegionRequest, AskedFromAWaitPointTheRequestStandsUntilTheRobotHasBeenInside) {
  RegionClient client({"amr_a", 1, milliseconds(500)}, three_regions(), 9);
  core::Nanoseconds now{0};
  EXPECT_TRUE(client.update(kWaitPoint, now).empty());
  auto tickets = client.request("a", now);
  ASSERT_EQ(tickets.size(), 1U);
  EXPECT_EQ(tickets[0].action, TicketAction::reserve);
  EXPECT_TRUE(client.request("a", now).empty()) << "asks once";
  EXPECT_TRUE(client.request("nowhere", now).empty());

  // Still outside the inflation region: the request is not withdrawn.
  EXPECT_TRUE(client.update(kWaitPoint, now).empty());
  EXPECT_TRUE(client.on_reply(reply_to(tickets[0], ReplyStatus::queued), now).empty());
  EXPECT_TRUE(client.update(kWaitPoint, now).empty());
  EXPECT_TRUE(client.on_reply(reply_to(tickets[0], ReplyStatus::granted), now).empty());
  EXPECT_TRUE(client.may_enter("a"));
  EXPECT_TRUE(client.update(kWaitPoint, now).empty()) << "granted at the wait point: kept";

  EXPECT_TRUE(client.update(kInMargin, now).empty());
  EXPECT_TRUE(client.update(kInside, now).empty());
  EXPECT_TRUE(client.update(kInMargin, now).empty());
  tickets = client.update(kWaitPoint, now);  // through and out again: released
  ASSERT_EQ(tickets.size(), 1U);
  EXPECT_EQ(tickets[0].action, TicketAction::release);
}

TEST(RegionRequest, ReleaseAllWithdrawsHeldAndPendingRegions) {
  RegionClient client({"amr_a", 1, milliseconds(500)}, three_regions(), 9);
  core::Nanoseconds now{0};
  const auto a = client.request("a", now);
  const auto b = client.request("b", now);
  ASSERT_EQ(a.size(), 1U);
  ASSERT_EQ(b.size(), 1U);
  (void)client.on_reply(reply_to(a[0], ReplyStatus::granted), now);
  const auto releases = client.release_all(now);
  ASSERT_EQ(releases.size(), 2U);
  for (const auto& t : releases) {
    EXPECT_EQ(t.action, TicketAction::release);
  }
  EXPECT_EQ(client.state("a"), GrantState::releasing);
  EXPECT_EQ(client.state("b"), GrantState::releasing);
  EXPECT_EQ(client.state("c"), GrantState::outside);
}

}  // namespace
}  // namespace amr::traffic
