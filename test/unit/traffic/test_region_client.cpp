#include "amr/traffic/region_client.hpp"

#include <gtest/gtest.h>

#include "arbiter_fixture.hpp"

namespace amr::traffic {
namespace {

using std::chrono::milliseconds;
using testing::kFar;
using testing::kInMargin;
using testing::kInside;
using testing::reply_to;
using testing::three_regions;

class RegionClientTest : public ::testing::Test {
 protected:
  RegionClient client_{RegionClientConfig{"amr_a", 3, milliseconds(500)}, three_regions(), 77};
  core::Nanoseconds now_{0};
  void tick(milliseconds dt) { now_ += dt; }
};

TEST_F(RegionClientTest, RequestsOnEnteringTheInflationRegionAndReleasesOnLeaving) {
  EXPECT_TRUE(client_.update(kFar, now_).empty());
  EXPECT_EQ(client_.state("a"), GrantState::outside);

  auto tickets = client_.update(kInMargin, now_);
  ASSERT_EQ(tickets.size(), 1U);
  const Ticket reserve = tickets[0];
  EXPECT_EQ(reserve.action, TicketAction::reserve);
  EXPECT_EQ(reserve.region_ids, std::vector<std::string>{"a"});
  EXPECT_EQ(reserve.robot_id, "amr_a");
  EXPECT_EQ(reserve.priority, 3);
  EXPECT_EQ(reserve.session, 77U);
  EXPECT_FALSE(client_.may_enter("a"));
  EXPECT_TRUE(client_.update(kInMargin, now_).empty()) << "asks once, not per pose";

  EXPECT_TRUE(client_.on_reply(reply_to(reserve, ReplyStatus::granted), now_).empty());
  EXPECT_TRUE(client_.may_enter("a"));
  EXPECT_TRUE(client_.update(kInside, now_).empty());

  tickets = client_.update(kFar, now_);
  ASSERT_EQ(tickets.size(), 1U);
  EXPECT_EQ(tickets[0].action, TicketAction::release);
  EXPECT_GT(tickets[0].seq, reserve.seq);
  EXPECT_EQ(client_.state("a"), GrantState::releasing);
  (void)client_.on_reply(reply_to(tickets[0], ReplyStatus::released), now_);
  EXPECT_EQ(client_.state("a"), GrantState::outside);
}

TEST_F(RegionClientTest, WaitsWhileQueuedWithItsPlace) {
  const auto t = client_.update(kInMargin, now_).at(0);
  (void)client_.on_reply(reply_to(t, ReplyStatus::queued, 2), now_);
  EXPECT_EQ(client_.state("a"), GrantState::queued);
  EXPECT_EQ(client_.queue_place("a"), 2U);
  EXPECT_FALSE(client_.may_enter("a"));
  tick(milliseconds(5000));
  EXPECT_TRUE(client_.update(kInMargin, now_).empty()) << "a queued request is not re-sent";
  (void)client_.on_reply(reply_to(t, ReplyStatus::granted), now_);
  EXPECT_TRUE(client_.may_enter("a"));
}

TEST_F(RegionClientTest, UnansweredRequestIsResentWithANewSeq) {
  const auto first = client_.update(kInMargin, now_).at(0);
  tick(milliseconds(400));
  EXPECT_TRUE(client_.update(kInMargin, now_).empty());
  tick(milliseconds(200));
  const auto again = client_.update(kInMargin, now_);
  ASSERT_EQ(again.size(), 1U);
  EXPECT_GT(again[0].seq, first.seq);
  // A late answer to the superseded ticket is ignored.
  (void)client_.on_reply(reply_to(first, ReplyStatus::granted), now_);
  EXPECT_FALSE(client_.may_enter("a"));
  (void)client_.on_reply(reply_to(again[0], ReplyStatus::granted), now_);
  EXPECT_TRUE(client_.may_enter("a"));
}

TEST_F(RegionClientTest, LeavingWhileWaitingCancels) {
  const auto t = client_.update(kInMargin, now_).at(0);
  (void)client_.on_reply(reply_to(t, ReplyStatus::queued, 1), now_);
  const auto cancel = client_.update(kFar, now_);
  ASSERT_EQ(cancel.size(), 1U);
  EXPECT_EQ(cancel[0].action, TicketAction::release);
}

TEST_F(RegionClientTest, GrantArrivingAfterLeavingIsGivenBack) {
  const auto t = client_.update(kInMargin, now_).at(0);
  (void)client_.update(kFar, now_);  // sends the release: the reserve's answer is now stale
  const auto after = client_.on_reply(reply_to(t, ReplyStatus::granted), now_);
  EXPECT_TRUE(after.empty());
  EXPECT_EQ(client_.state("a"), GrantState::releasing);
}

TEST_F(RegionClientTest, ServerRestartReassertsWithoutStoppingTheRobot) {
  const auto t = client_.update(kInside, now_).at(0);
  (void)client_.on_reply(reply_to(t, ReplyStatus::granted), now_);
  const auto again = client_.on_server_restarted(now_);
  ASSERT_EQ(again.size(), 1U);
  EXPECT_EQ(again[0].action, TicketAction::reserve);
  EXPECT_TRUE(client_.may_enter("a")) << "keeps the grant while it is re-asserted";
  (void)client_.on_reply(reply_to(again[0], ReplyStatus::granted), now_);
  EXPECT_TRUE(client_.may_enter("a"));
}

TEST_F(RegionClientTest, ReassertAnsweredQueuedStopsTheRobot) {
  const auto t = client_.update(kInside, now_).at(0);
  (void)client_.on_reply(reply_to(t, ReplyStatus::granted), now_);
  const auto again = client_.on_server_restarted(now_).at(0);
  (void)client_.on_reply(reply_to(again, ReplyStatus::queued, 1), now_);
  EXPECT_FALSE(client_.may_enter("a"));
}

TEST_F(RegionClientTest, RegionStateReconciles) {
  const auto t = client_.update(kInside, now_).at(0);
  (void)client_.on_reply(reply_to(t, ReplyStatus::granted), now_);
  RegionStatus s;
  s.region_id = "a";
  s.holder = "someone_else";
  EXPECT_TRUE(client_.on_region_state({s}, now_).empty()) << "too fresh to disagree";
  tick(milliseconds(600));
  const auto reassert = client_.on_region_state({s}, now_);
  ASSERT_EQ(reassert.size(), 1U);
  EXPECT_EQ(reassert[0].action, TicketAction::reserve);

  // A grant from an earlier run of this robot, far from the region, is released.
  RegionClient fresh(RegionClientConfig{"amr_a", 0, milliseconds(500)}, three_regions(), 78);
  (void)fresh.update(kFar, now_);
  RegionStatus b;
  b.region_id = "b";
  b.holder = "amr_a";
  const auto release = fresh.on_region_state({b}, now_ + milliseconds(600));
  ASSERT_EQ(release.size(), 1U);
  EXPECT_EQ(release[0].action, TicketAction::release);
  EXPECT_EQ(release[0].region_ids, std::vector<std::string>{"b"});
}

// Replies on two topics (ticket_reply_per_robot's fallback) may cross: a "queued" read after
// its "granted" must not leave the robot waiting for a region the server says it holds.
TEST_F(RegionClientTest, QueuedWhileTheServerSaysItHoldsAsksAgainAndIsGranted) {
  const auto t = client_.update(kInMargin, now_).at(0);
  (void)client_.on_reply(reply_to(t, ReplyStatus::granted), now_);
  (void)client_.on_reply(reply_to(t, ReplyStatus::queued, 1), now_);
  ASSERT_EQ(client_.state("a"), GrantState::queued);
  RegionStatus s;
  s.region_id = "a";
  s.holder = "amr_a";
  EXPECT_TRUE(client_.on_region_state({s}, now_).empty()) << "too fresh to disagree";
  tick(milliseconds(600));
  const auto again = client_.on_region_state({s}, now_);
  ASSERT_EQ(again.size(), 1U);
  EXPECT_EQ(again[0].action, TicketAction::reserve);
  EXPECT_FALSE(client_.may_enter("a")) << "it waits for the answer";
  (void)client_.on_reply(reply_to(again[0], ReplyStatus::granted), now_);
  EXPECT_TRUE(client_.may_enter("a"));
}

TEST_F(RegionClientTest, UnsolicitedReleaseInsideAsksAgain) {
  const auto t = client_.update(kInside, now_).at(0);
  (void)client_.on_reply(reply_to(t, ReplyStatus::granted), now_);
  TicketReply op;
  op.robot_id = "amr_a";
  op.region_ids = {"a"};
  op.status = ReplyStatus::released;
  op.reason = ReplyReason::operator_release;
  const auto again = client_.on_reply(op, now_);
  ASSERT_EQ(again.size(), 1U);
  EXPECT_EQ(again[0].action, TicketAction::reserve);
  EXPECT_FALSE(client_.may_enter("a"));
}

TEST_F(RegionClientTest, DeniedUnknownRegionIsUnavailableAndOtherRepliesIgnored) {
  const auto t = client_.update(kInMargin, now_).at(0);
  TicketReply other = reply_to(t, ReplyStatus::granted);
  other.robot_id = "amr_b";
  (void)client_.on_reply(other, now_);
  EXPECT_FALSE(client_.may_enter("a"));
  TicketReply stale_session = reply_to(t, ReplyStatus::granted);
  stale_session.session = 1;
  (void)client_.on_reply(stale_session, now_);
  EXPECT_FALSE(client_.may_enter("a"));
  TicketReply denied = reply_to(t, ReplyStatus::denied);
  denied.reason = ReplyReason::unknown_region;
  (void)client_.on_reply(denied, now_);
  EXPECT_EQ(client_.state("a"), GrantState::unavailable);
  EXPECT_FALSE(client_.may_enter("a"));
}

// Two clients drive through region "a" in opposite directions against a real arbiter; the
// higher priority passes first and they are never granted together.
TEST(RegionClientWithArbiter, NarrowPassageIsSharedOneAtATime) {
  core::SimClock clock;
  RegionArbiter arbiter(ArbiterConfig{}, three_regions(), clock);
  RegionClient a(RegionClientConfig{"amr_a", 1, milliseconds(500)}, three_regions(), 1);
  RegionClient b(RegionClientConfig{"amr_b", 5, milliseconds(500)}, three_regions(), 1);
  // A third robot holds the region while both arrive, so both queue and priority decides.
  ASSERT_EQ(arbiter.handle({"amr_c", {"a"}, TicketAction::reserve, 1, 1, 0})[0].status,
            ReplyStatus::granted);
  core::Vec2 pa{-3.0, 1.0};
  core::Vec2 pb{5.0, 1.0};
  std::vector<std::string> entries;
  auto route = [&](std::vector<Ticket> tickets) {
    while (!tickets.empty()) {
      std::vector<Ticket> next;
      for (const auto& t : tickets) {
        for (const auto& reply : arbiter.handle(t)) {
          for (RegionClient* c : {&a, &b}) {
            for (auto& more : c->on_reply(reply, clock.now())) {
              next.push_back(more);
            }
          }
        }
      }
      tickets = std::move(next);
    }
  };
  auto drive = [&](RegionClient& c, core::Vec2& p, double dx, const std::string& name) {
    core::Vec2 next{p.x + dx, p.y};
    const bool enters_hull = !three_regions()[0].contains(p) && three_regions()[0].contains(next);
    if (enters_hull && !c.may_enter("a")) {
      return;  // wait at the edge of the hull
    }
    if (enters_hull) {
      entries.push_back(name);
    }
    p = next;
    route(c.update(p, clock.now()));
  };
  for (int i = 0; i < 400; ++i) {
    clock.advance(milliseconds(100));
    if (i == 60) {
      ASSERT_EQ(a.state("a"), GrantState::queued);
      ASSERT_EQ(b.state("a"), GrantState::queued);
      route({Ticket{"amr_c", {"a"}, TicketAction::release, 1, 2, 0}});
    }
    if (pa.x < 6.0) {
      drive(a, pa, 0.1, "amr_a");
    }
    if (pb.x > -4.0) {
      drive(b, pb, -0.1, "amr_b");
    }
    ASSERT_FALSE(a.may_enter("a") && b.may_enter("a"));
    const bool a_in = three_regions()[0].contains(pa);
    const bool b_in = three_regions()[0].contains(pb);
    ASSERT_FALSE(a_in && b_in) << "both robots in the region at step " << i;
  }
  EXPECT_GE(pa.x, 6.0);
  EXPECT_LE(pb.x, -4.0);
  EXPECT_EQ(entries, (std::vector<std::string>{"amr_b", "amr_a"}));
  EXPECT_FALSE(arbiter.holder_of("a"));
}

}  // namespace
}  // namespace amr::traffic
