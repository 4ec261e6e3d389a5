#include "amr/robot/robot_inbox.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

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

// Near lists and deltas (relay_radius_m) between two drains add up; the newest pose of each
// robot is what the drain hands over.
TEST(RobotInbox, FleetSamplesBetweenDrainsMergeById) {
  RobotInbox inbox;
  const comm::RobotHandlers h = inbox.handlers();
  const auto entry = [](const char* id, std::int64_t stamp) {
    comm::FleetEntry e;
    e.pose.robot_id = id;
    e.pose.stamp_ns = stamp;
    e.alive = true;
    return e;
  };
  h.on_multi_robot({entry("amr_a", 1), entry("amr_b", 1)});
  h.on_multi_robot({entry("amr_b", 2)});
  h.on_multi_robot({entry("amr_c", 2), entry("amr_a", 0)});
  const InboxBatch b = inbox.drain();
  ASSERT_TRUE(b.fleet);
  ASSERT_EQ(b.fleet->size(), 3U);
  EXPECT_EQ((*b.fleet)[0].pose.robot_id, "amr_a");
  EXPECT_EQ((*b.fleet)[0].pose.stamp_ns, 1) << "a late, older pose does not replace";
  EXPECT_EQ((*b.fleet)[1].pose.stamp_ns, 2);
  EXPECT_EQ((*b.fleet)[2].pose.robot_id, "amr_c");
  EXPECT_FALSE(inbox.drain().fleet);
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

/// Records what the inbox routes to it (one routed handler at a time, as the inbox promises:
/// `inside` would exceed 1 otherwise).
class RecordingFeed final : public InboxFeed {
 public:
  void on_multi_robot(const std::vector<comm::FleetEntry>& fleet) override {
    enter();
    fleets += fleet.size();
    leave();
  }
  void on_ticket_reply(const traffic::TicketReply& r) override {
    enter();
    seqs.push_back(r.seq);
    leave();
  }
  bool on_prohibition_mask(const comm::Grid8Sample& m) override {
    prohibition_versions.push_back(m.version);
    return true;
  }
  bool on_lane_mask(const comm::Grid16Sample&) override { return false; }

  std::size_t fleets = 0;
  std::vector<std::uint64_t> seqs;
  std::vector<std::uint32_t> prohibition_versions;
  std::atomic<int> most_inside{0};

 private:
  void enter() {
    const int n = ++inside_;
    most_inside = std::max(most_inside.load(), n);
  }
  void leave() { --inside_; }
  std::atomic<int> inside_{0};
};

TEST(RobotInbox, AnAttachedFeedGetsWhatWasQueuedThenEveryRoutedMessageAtOnce) {
  RobotInbox inbox;
  const comm::RobotHandlers h = inbox.handlers();
  h.on_ticket_reply(reply(1));
  h.on_multi_robot({comm::FleetEntry{}});
  h.on_prohibition_mask(map_version(3));
  comm::Grid16Sample lanes;
  lanes.version = 4;
  h.on_lane_mask(lanes);

  RecordingFeed feed;
  inbox.attach(&feed);
  EXPECT_EQ(feed.seqs, std::vector<std::uint64_t>{1}) << "queued replies are handed over";
  EXPECT_EQ(feed.fleets, 1U);
  EXPECT_EQ(feed.prohibition_versions, std::vector<std::uint32_t>{3});
  h.on_ticket_reply(reply(2));
  h.on_multi_robot({comm::FleetEntry{}, comm::FleetEntry{}});
  h.on_prohibition_mask(map_version(5));
  EXPECT_EQ(feed.seqs, (std::vector<std::uint64_t>{1, 2}));
  EXPECT_EQ(feed.fleets, 3U);

  // The planning thread still gets the masks (to replan), marked as already in the layers
  // when the feed took them; the fleet and the replies it does not see.
  InboxBatch b = inbox.drain();
  EXPECT_TRUE(b.replies.empty());
  EXPECT_FALSE(b.fleet);
  ASSERT_TRUE(b.prohibition_mask);
  EXPECT_EQ(b.prohibition_mask->version, 5U);
  EXPECT_TRUE(b.prohibition_mask_fed);
  ASSERT_TRUE(b.lane_mask);
  EXPECT_FALSE(b.lane_mask_fed) << "the feed declined it: the planning thread applies it";

  inbox.attach(nullptr);
  h.on_ticket_reply(reply(3));
  EXPECT_EQ(feed.seqs.size(), 2U);
  b = inbox.drain();
  ASSERT_EQ(b.replies.size(), 1U) << "detached: replies queue again";
  EXPECT_EQ(b.replies[0].seq, 3U);
}

TEST(RobotInbox, AFeedIsCalledByOneListenerAtATimePerTopic) {
  RobotInbox inbox;
  const comm::RobotHandlers h = inbox.handlers();
  RecordingFeed feed;
  inbox.attach(&feed);
  constexpr int kEach = 2000;
  auto fleet_writer = [&] {
    for (int i = 0; i < kEach; ++i) {
      h.on_multi_robot({comm::FleetEntry{}});
    }
  };
  std::thread a(fleet_writer);  // /multi_robot on two receive threads (shared memory and UDP)
  std::thread b(fleet_writer);
  a.join();
  b.join();
  EXPECT_EQ(feed.fleets, 2U * kEach);
  EXPECT_EQ(feed.most_inside.load(), 1);
}

}  // namespace
}  // namespace amr::robot
