// The region client and the robot's route: a grant is kept while the route leads into the
// region (a back-up out of its margin is not passing through), and a request made from outside
// is handed back once the route no longer leads in (off_route_release).
#include <gtest/gtest.h>

#include "amr/traffic/region_client.hpp"
#include "arbiter_fixture.hpp"

namespace amr::traffic {
namespace {

using std::chrono::milliseconds;
using testing::kFar;
using testing::kInMargin;
using testing::reply_to;
using testing::three_regions;

constexpr core::Vec2 kJustOut{-0.8, 1.0};  // a back-up's length out of the margin

RegionClient robot_client() {
  return RegionClient{RegionClientConfig{"amr_a", 3, milliseconds(500), milliseconds(2000)},
                      three_regions(), 77};
}

TEST(RegionClientRoute, BackingOutOfTheMarginKeepsTheGrantWhileTheRouteLeadsIn) {
  RegionClient client = robot_client();
  core::Nanoseconds now{0};
  const auto reserve = client.update(kInMargin, now).at(0);
  (void)client.on_reply(reply_to(reserve, ReplyStatus::granted), now);
  ASSERT_TRUE(client.may_enter("a"));
  for (int i = 0; i < 50; ++i) {  // 5 s of recovery outside the margin, route still leading in
    client.keep_for_route("a");
    now += milliseconds(100);
    EXPECT_TRUE(client.update(kJustOut, now).empty()) << "cycle " << i;
  }
  EXPECT_TRUE(client.may_enter("a"));
  // The route changed (passed, or a plan around): leaving releases at once, as before.
  now += milliseconds(100);
  const auto tickets = client.update(kJustOut, now);
  ASSERT_EQ(tickets.size(), 1U);
  EXPECT_EQ(tickets[0].action, TicketAction::release);
}

TEST(RegionClientRoute, WithoutTheRouteLeavingTheMarginReleasesAsBefore) {
  RegionClient client = robot_client();
  const auto reserve = client.update(kInMargin, core::Nanoseconds{0}).at(0);
  (void)client.on_reply(reply_to(reserve, ReplyStatus::granted), core::Nanoseconds{0});
  const auto tickets = client.update(kJustOut, core::Nanoseconds{100'000'000});
  ASSERT_EQ(tickets.size(), 1U);
  EXPECT_EQ(tickets[0].action, TicketAction::release);
}

TEST(RegionClientRoute, AGrantFromOutsideIsHandedBackOnceTheRouteNoLongerLeadsIn) {
  RegionClient client = robot_client();
  core::Nanoseconds now{0};
  const auto reserve = client.request("a", now).at(0);
  (void)client.on_reply(reply_to(reserve, ReplyStatus::granted), now);
  for (int i = 0; i < 30; ++i) {  // waiting at a wait point, the route leading in
    client.keep_for_route("a");
    now += milliseconds(100);
    EXPECT_TRUE(client.update(kFar, now).empty());
  }
  ASSERT_TRUE(client.may_enter("a"));
  // A new plan goes around the region: kept for off_route_release (2 s), then handed back.
  std::vector<Ticket> tickets;
  int cycles = 0;
  while (tickets.empty() && cycles < 100) {
    now += milliseconds(100);
    tickets = client.update(kFar, now);
    ++cycles;
  }
  ASSERT_EQ(tickets.size(), 1U);
  EXPECT_EQ(tickets[0].action, TicketAction::release);
  EXPECT_EQ(tickets[0].region_ids, std::vector<std::string>{"a"});
  EXPECT_GE(cycles, 20);
  EXPECT_LE(cycles, 21);
}

TEST(RegionClientRoute, WithoutOffRouteReleaseARequestFromOutsideStands) {
  RegionClient client{RegionClientConfig{"observer", 1, milliseconds(500)}, three_regions(), 5};
  const auto reserve = client.request("a", core::Nanoseconds{0}).at(0);
  (void)client.on_reply(reply_to(reserve, ReplyStatus::granted), core::Nanoseconds{0});
  for (int i = 1; i <= 600; ++i) {
    EXPECT_TRUE(client.update(kFar, core::Nanoseconds{i * 100'000'000LL}).empty());
  }
  EXPECT_TRUE(client.may_enter("a"));
}

TEST(RegionClientRoute, KeepingARegionNeverAsksForIt) {
  RegionClient client = robot_client();
  client.keep_for_route("a");  // nothing asked yet: keeping is no request
  EXPECT_TRUE(client.update(kFar, core::Nanoseconds{0}).empty());
  EXPECT_EQ(client.state("a"), GrantState::outside);
}

}  // namespace
}  // namespace amr::traffic
