#include "amr/robot/robot_inbox.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace amr::robot {
namespace {

comm::Grid8Sample map_version(std::uint32_t v) {
  comm::Grid8Sample m;
  core::GridGeometry g;
  g.width = 2;
  g.height = 2;
  g.resolution_m = 0.5;
  m.grid = core::Grid<std::uint8_t>(g, 0);
  m.version = v;
  return m;
}

traffic::TicketReply reply(std::uint64_t seq) {
  traffic::TicketReply r;
  r.robot_id = "amr_a";
  r.seq = seq;
  return r;
}

TEST(RobotInbox, LatchedTopicsKeepTheNewestRepliesKeepEveryOne) {
  RobotInbox inbox;
  const comm::RobotHandlers h = inbox.handlers();
  EXPECT_FALSE(inbox.latest_map());
  h.on_map(map_version(1));
  h.on_map(map_version(2));
  h.on_ticket_reply(reply(1));
  h.on_ticket_reply(reply(2));
  h.on_server_presence(true);
  h.on_rejected({comm::Topic::map, "bad"});

  InboxBatch b = inbox.drain();
  ASSERT_TRUE(b.map);
  EXPECT_EQ(b.map->version, 2U);
  ASSERT_EQ(b.replies.size(), 2U);
  EXPECT_EQ(b.replies[0].seq, 1U);
  EXPECT_EQ(b.replies[1].seq, 2U);
  EXPECT_EQ(b.server_presence, std::vector<bool>{true});
  ASSERT_EQ(b.rejections.size(), 1U);

  const InboxBatch empty = inbox.drain();
  EXPECT_FALSE(empty.map);
  EXPECT_TRUE(empty.replies.empty());
  ASSERT_TRUE(inbox.latest_map()) << "start-up still sees the map after a drain";
  EXPECT_EQ(inbox.latest_map()->version, 2U);
}

TEST(RobotInbox, ListenerThreadsAndTheDrainingThreadLoseNothing) {
  RobotInbox inbox;
  const comm::RobotHandlers h = inbox.handlers();
  constexpr std::uint64_t kReplies = 5000;
  std::thread listener([&] {
    for (std::uint64_t i = 1; i <= kReplies; ++i) {
      h.on_ticket_reply(reply(i));
    }
  });
  std::uint64_t seen = 0;
  std::uint64_t last = 0;
  bool ordered = true;
  while (seen < kReplies) {
    for (const auto& r : inbox.drain().replies) {
      ordered = ordered && r.seq == last + 1;
      last = r.seq;
      ++seen;
    }
  }
  listener.join();
  EXPECT_TRUE(ordered);
  EXPECT_EQ(seen, kReplies);
}

}  // namespace
}  // namespace amr::robot
