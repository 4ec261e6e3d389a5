// The region client across a server restart (issue 17): it addresses its tickets to the
// incarnation that answered it, a re-sent request carries how long it has waited, and a
// holder whose re-assertion is refused as stale keeps its grant while it asks again.
#include <gtest/gtest.h>

#include "amr/traffic/region_client.hpp"
#include "arbiter_fixture.hpp"

namespace amr::traffic {
namespace {

using std::chrono::milliseconds;
using testing::kInMargin;
using testing::kInside;
using testing::three_regions;

/// The fixture's answer to `t`, from server incarnation `epoch`.
TicketReply reply_to(const Ticket& t, ReplyStatus status, std::uint64_t epoch,
                     ReplyReason reason = ReplyReason::none) {
  TicketReply r = testing::reply_to(t, status);
  r.reason = reason;
  r.server_epoch = epoch;
  return r;
}

TEST(RegionClientRestart, TicketsCarryTheEpochOfTheServerThatAnswered) {
  RegionClient client({"amr_a", 1, milliseconds(500)}, three_regions(), 7);
  core::Nanoseconds now{0};
  const auto first = client.update(kInMargin, now);
  ASSERT_EQ(first.size(), 1U);
  EXPECT_EQ(first[0].server_epoch, 0U) << "no server heard yet";
  // Another robot's reply names the incarnation too.
  TicketReply other;
  other.robot_id = "amr_b";
  other.region_ids = {"b"};
  other.seq = 3;
  other.status = ReplyStatus::granted;
  other.server_epoch = 41;
  (void)client.on_reply(other, now);
  EXPECT_EQ(client.server_epoch(), 41U);
  (void)client.on_reply(reply_to(first[0], ReplyStatus::granted, 42), now);
  EXPECT_EQ(client.server_epoch(), 42U);
  const auto release = client.update({-5.0, 1.0}, now);
  ASSERT_EQ(release.size(), 1U);
  EXPECT_EQ(release[0].server_epoch, 42U);
}

TEST(RegionClientRestart, ReSentRequestCarriesHowLongItHasWaited) {
  RegionClient client({"amr_a", 1, milliseconds(500)}, three_regions(), 7);
  core::Nanoseconds now{0};
  const auto first = client.update(kInMargin, now);
  ASSERT_EQ(first.size(), 1U);
  EXPECT_EQ(first[0].waited, core::Nanoseconds{0});
  (void)client.on_reply(reply_to(first[0], ReplyStatus::queued, 5), now);
  now += milliseconds(4200);
  const auto again = client.on_server_restarted(now);
  ASSERT_EQ(again.size(), 1U);
  EXPECT_EQ(again[0].action, TicketAction::reserve);
  EXPECT_EQ(again[0].waited, milliseconds(4200));
  EXPECT_EQ(again[0].server_epoch, 5U) << "the new server answers stale_epoch, then we learn";
  // The new incarnation refuses it as stale: asked again, still counting from the first ask.
  now += milliseconds(100);
  const auto retry =
      client.on_reply(reply_to(again[0], ReplyStatus::denied, 6, ReplyReason::stale_epoch), now);
  ASSERT_EQ(retry.size(), 1U);
  EXPECT_EQ(retry[0].server_epoch, 6U);
  EXPECT_EQ(retry[0].waited, milliseconds(4300));
}

TEST(RegionClientRestart, HolderKeepsItsGrantWhileItsReassertionIsRefusedAsStale) {
  RegionClient client({"amr_a", 1, milliseconds(500)}, three_regions(), 7);
  core::Nanoseconds now{0};
  const auto first = client.update(kInMargin, now);
  (void)client.on_reply(reply_to(first[0], ReplyStatus::granted, 5), now);
  (void)client.update(kInside, now);
  ASSERT_TRUE(client.may_enter("a"));
  const auto reassert = client.on_server_restarted(now);
  ASSERT_EQ(reassert.size(), 1U);
  EXPECT_TRUE(client.may_enter("a")) << "a robot inside does not stop for a restart";
  const auto again =
      client.on_reply(reply_to(reassert[0], ReplyStatus::denied, 6, ReplyReason::stale_epoch), now);
  ASSERT_EQ(again.size(), 1U);
  EXPECT_EQ(again[0].action, TicketAction::reserve);
  EXPECT_EQ(again[0].server_epoch, 6U);
  EXPECT_TRUE(client.may_enter("a"));
  (void)client.on_reply(reply_to(again[0], ReplyStatus::granted, 6), now);
  EXPECT_TRUE(client.may_enter("a"));
}

}  // namespace
}  // namespace amr::traffic
