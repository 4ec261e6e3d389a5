// The traffic server node on the in-process bus: deterministic, on a simulated clock.
#include <gtest/gtest.h>
#include <poll.h>

#include <chrono>

#include "amr/comm/inprocess_bus.hpp"
#include "amr/config/config_error.hpp"
#include "amr/config/regions_config.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "server_node.hpp"

namespace amr {
namespace {

constexpr const char* kRegions =
    "- {id: narrow, polygon: [[4, -1], [6, -1], [6, 1], [4, 1]], margin: 0.5}\n"
    "- {id: dock, polygon: [[10, 0], [12, 0], [12, 2]], margin: 0.3}\n";

class ServerNodeTest : public ::testing::Test {
 protected:
  void SetUp() override {
    config_.regions = dir_.write("regions.yaml", kRegions);
    config_.robots = {"amr_a"};
    // Not about restarts (test_region_arbiter_restart, wire_faults): no grace before grants.
    config_.arbiter.restart_grace_s = 0.0;
    configure(config_);
    sources_.regions =
        [](const std::filesystem::path& p) -> core::Result<std::vector<core::Region>> {
      try {
        return config::load_regions_file(p, 0.5);
      } catch (const config::ConfigError& e) {
        return core::make_error(core::ErrorCode::parse_error, e.what());
      }
    };
    server_port_ = std::move(bus_.make_server_port().value());
    node_ = std::make_unique<tools::TrafficServerNode>(config_, sources_, *server_port_, clock_);
    ASSERT_TRUE(node_->start().ok());
    robot_ = std::move(bus_.make_robot_port("amr_a").value());
    comm::RobotHandlers h;
    h.on_regions = [this](const comm::RegionsSample& r) { regions_ = r; };
    h.on_ticket_reply = [this](const traffic::TicketReply& r) { replies_.push_back(r); };
    h.on_region_state = [this](const std::vector<traffic::RegionStatus>& s) { states_ = s; };
    h.on_multi_robot = [this](const std::vector<comm::FleetEntry>& f) {
      fleet_ = f;
      ++fleet_messages_;
    };
    ASSERT_TRUE(robot_->start(h).ok());
    settle();
  }
  virtual void configure(traffic::TrafficConfig& /*config*/) {}
  /// Delivers what robots sent and lets the node handle it, without its timers (tick()).
  void handle_events() {
    bus_.pump();
    node_->process_events();
    bus_.pump();
  }
  bool wake_fd_readable() const {
    pollfd p{node_->wake_fd(), POLLIN, 0};
    return ::poll(&p, 1, 0) == 1;
  }
  void settle() {
    for (int i = 0; i < 5; ++i) {
      bus_.pump();
      node_->process_events();
      node_->tick();
    }
  }

  test_support::TempDir dir_;
  traffic::TrafficConfig config_;
  traffic::MapSources sources_;
  core::SimClock clock_;
  comm::InProcessBus bus_;
  std::unique_ptr<comm::ServerPort> server_port_;
  std::unique_ptr<tools::TrafficServerNode> node_;
  std::unique_ptr<comm::RobotPort> robot_;
  std::optional<comm::RegionsSample> regions_;
  std::vector<traffic::TicketReply> replies_;
  std::vector<traffic::RegionStatus> states_;
  std::vector<comm::FleetEntry> fleet_;
  int fleet_messages_ = 0;
};

class CappedRelayTest : public ServerNodeTest {
 protected:
  void configure(traffic::TrafficConfig& c) override { c.relay_max_rate_hz = 10.0; }
};

TEST_F(ServerNodeTest, TicketsAreArbitratedAndStatePublished) {
  ASSERT_TRUE(regions_);
  EXPECT_EQ(regions_->regions.size(), 2U);
  ASSERT_TRUE(
      robot_->send_ticket({"amr_a", {"narrow"}, traffic::TicketAction::reserve, 1, 1, 0}).ok());
  settle();
  ASSERT_EQ(replies_.size(), 1U);
  EXPECT_EQ(replies_[0].status, traffic::ReplyStatus::granted);
  ASSERT_EQ(states_.size(), 2U);
  EXPECT_EQ(states_[0].holder, "amr_a");
  const std::string status = node_->control("status");
  EXPECT_NE(status.find("narrow  holder=amr_a"), std::string::npos) << status;
  EXPECT_NE(status.find("regions v1"), std::string::npos) << status;
  // Unknown region: a clear denial, the server carries on.
  ASSERT_TRUE(
      robot_->send_ticket({"amr_a", {"moon"}, traffic::TicketAction::reserve, 1, 2, 0}).ok());
  settle();
  ASSERT_EQ(replies_.size(), 2U);
  EXPECT_EQ(replies_[1].reason, traffic::ReplyReason::unknown_region);
}

TEST_F(ServerNodeTest, PosesAreRelayedAndLostRobotsMarked) {
  ASSERT_TRUE(robot_->publish_pose({"amr_a", {1, 2, 0}, {}, 0.3, 5}).ok());
  clock_.advance(core::from_seconds(1.0));
  settle();
  ASSERT_EQ(fleet_.size(), 1U);
  EXPECT_TRUE(fleet_[0].alive);
  bus_.set_robot_alive("amr_a", false);
  clock_.advance(core::from_seconds(1.0));
  settle();
  ASSERT_EQ(fleet_.size(), 1U);
  EXPECT_FALSE(fleet_[0].alive) << "lost, not vanished";
  EXPECT_NE(node_->control("status").find("LOST"), std::string::npos);
}

// Event-driven relay: the clock stands still (no heartbeat falls due), yet every new pose goes
// out on /multi_robot as soon as the node handles it; the listener's event wakes the loop.
TEST_F(ServerNodeTest, EachNewPoseIsRelayedAtOnceAndWakesTheEventThread) {
  EXPECT_FALSE(wake_fd_readable());
  ASSERT_TRUE(robot_->publish_pose({"amr_a", {1, 2, 0}, {}, 0.3, 5}).ok());
  bus_.pump();
  EXPECT_TRUE(wake_fd_readable()) << "a queued event signals the loop";
  node_->process_events();
  EXPECT_FALSE(wake_fd_readable()) << "drained with the events";
  bus_.pump();
  ASSERT_EQ(fleet_.size(), 1U);
  EXPECT_DOUBLE_EQ(fleet_[0].pose.pose.x, 1.0);
  const int before = fleet_messages_;
  ASSERT_TRUE(robot_->publish_pose({"amr_a", {3, 2, 0}, {}, 0.3, 6}).ok());
  handle_events();
  EXPECT_EQ(fleet_messages_, before + 1);
  ASSERT_EQ(fleet_.size(), 1U);
  EXPECT_DOUBLE_EQ(fleet_[0].pose.pose.x, 3.0);
  // Nothing new: the heartbeat alone republishes, once its period (1 / 10 Hz) has passed.
  node_->tick();
  bus_.pump();
  EXPECT_EQ(fleet_messages_, before + 1);
  clock_.advance(core::from_seconds(0.1));
  node_->tick();
  bus_.pump();
  EXPECT_EQ(fleet_messages_, before + 2);
}

TEST_F(ServerNodeTest, TicketRepliesCarryTheServersWriteStamp) {
  ASSERT_TRUE(
      robot_->send_ticket({"amr_a", {"narrow"}, traffic::TicketAction::reserve, 1, 1, 0}).ok());
  const auto t0 = std::chrono::system_clock::now().time_since_epoch();
  handle_events();
  const auto t1 = std::chrono::system_clock::now().time_since_epoch();
  ASSERT_EQ(replies_.size(), 1U);
  EXPECT_GE(replies_[0].stamp_ns, std::chrono::duration_cast<std::chrono::nanoseconds>(t0).count());
  EXPECT_LE(replies_[0].stamp_ns, std::chrono::duration_cast<std::chrono::nanoseconds>(t1).count());
}

// With relay_max_rate_hz, a pose arriving sooner than 1 / cap after the last publication is
// held and goes out (with the newest pose) when the cap allows, via tick().
TEST_F(CappedRelayTest, PosesFasterThanTheCapAreCoalescedIntoTheNextSlot) {
  ASSERT_TRUE(robot_->publish_pose({"amr_a", {1, 2, 0}, {}, 0.3, 5}).ok());
  handle_events();
  ASSERT_EQ(fleet_.size(), 1U);
  const int before = fleet_messages_;
  ASSERT_TRUE(robot_->publish_pose({"amr_a", {3, 2, 0}, {}, 0.3, 6}).ok());
  ASSERT_TRUE(robot_->publish_pose({"amr_a", {4, 2, 0}, {}, 0.3, 7}).ok());
  handle_events();
  node_->tick();
  bus_.pump();
  EXPECT_EQ(fleet_messages_, before) << "held by the cap";
  clock_.advance(core::from_seconds(0.05));
  EXPECT_EQ(node_->idle_timeout(std::chrono::milliseconds(1000)), std::chrono::milliseconds(50));
  EXPECT_EQ(node_->idle_timeout(std::chrono::milliseconds(5)), std::chrono::milliseconds(5));
  node_->tick();
  bus_.pump();
  EXPECT_EQ(fleet_messages_, before);
  clock_.advance(core::from_seconds(0.05));
  node_->tick();
  bus_.pump();
  EXPECT_EQ(fleet_messages_, before + 1) << "one publication for both poses";
  EXPECT_DOUBLE_EQ(fleet_[0].pose.pose.x, 4.0);
}

class CappedStateTest : public ServerNodeTest {
 protected:
  void configure(traffic::TrafficConfig& c) override {
    c.region_state_max_rate_hz = 10.0;
    c.relay_rate_hz = 1.0;  // the heartbeat's timer stays out of idle_timeout's way
  }
  int state_messages() const { return state_messages_; }
  void SetUp() override {
    ServerNodeTest::SetUp();
    comm::RobotHandlers h;
    h.on_region_state = [this](const std::vector<traffic::RegionStatus>& s) {
      last_state_ = s;
      ++state_messages_;
    };
    watcher_ = std::move(bus_.make_robot_port("amr_w").value());
    ASSERT_TRUE(watcher_->start(h).ok());
    bus_.pump();
    state_messages_ = 0;
  }
  std::unique_ptr<comm::RobotPort> watcher_;
  std::vector<traffic::RegionStatus> last_state_;
  int state_messages_ = 0;
};

// region_state_max_rate_hz: the replies go out at once, changes of region state closer than
// the cap's period go out as one list (the newest) when tick() finds the slot open.
TEST_F(CappedStateTest, ChangesFasterThanTheCapGoOutAsOneListButRepliesAtOnce) {
  clock_.advance(core::from_seconds(1.0));  // the start-up publication's slot has passed
  node_->tick();                            // and the heartbeat is sent
  bus_.pump();
  ASSERT_TRUE(
      robot_->send_ticket({"amr_a", {"narrow"}, traffic::TicketAction::reserve, 1, 1, 0}).ok());
  handle_events();
  ASSERT_EQ(replies_.size(), 1U);
  EXPECT_EQ(replies_[0].status, traffic::ReplyStatus::granted);
  ASSERT_EQ(state_messages(), 1) << "the first change goes out at once";
  ASSERT_TRUE(
      robot_->send_ticket({"amr_a", {"narrow"}, traffic::TicketAction::release, 1, 2, 0}).ok());
  handle_events();
  ASSERT_TRUE(
      robot_->send_ticket({"amr_a", {"narrow"}, traffic::TicketAction::reserve, 1, 3, 0}).ok());
  handle_events();
  node_->tick();
  bus_.pump();
  EXPECT_EQ(replies_.size(), 3U) << "replies are not held";
  EXPECT_EQ(state_messages(), 1) << "held by the cap";
  // The loop wakes for the held state, not only for the 1 s heartbeat.
  EXPECT_EQ(node_->idle_timeout(std::chrono::milliseconds(1000)), std::chrono::milliseconds(100));
  clock_.advance(core::from_seconds(0.1));
  node_->tick();
  bus_.pump();
  ASSERT_EQ(state_messages(), 2) << "one list for both changes";
  ASSERT_FALSE(last_state_.empty());
  EXPECT_EQ(last_state_[0].holder, "amr_a");
  node_->tick();
  bus_.pump();
  EXPECT_EQ(state_messages(), 2) << "nothing new, nothing sent";
}

class NearRelayTest : public ServerNodeTest {
 protected:
  void configure(traffic::TrafficConfig& c) override {
    c.relay_radius_m = 3.0;
    c.robots = {"amr_a", "amr_b", "amr_c"};
  }
  /// A robot port that keeps every fleet list it reads (/multi_robot and its own /fleet).
  struct Listener {
    std::unique_ptr<comm::RobotPort> port;
    std::vector<std::vector<std::string>> lists;  ///< ids of each list, in arrival order
  };
  std::unique_ptr<Listener> listen(const std::string& id) {
    auto l = std::make_unique<Listener>();
    l->port = std::move(bus_.make_robot_port(id).value());
    comm::RobotHandlers h;
    h.on_multi_robot = [raw = l.get()](const std::vector<comm::FleetEntry>& f) {
      std::vector<std::string> ids;
      for (const auto& e : f) {
        ids.push_back(e.pose.robot_id);
      }
      raw->lists.push_back(ids);
    };
    EXPECT_TRUE(l->port->start(h).ok());
    return l;
  }
};

// relay_radius_m: a new pose goes at once only to the robots near it (or that it left), and a
// robot that comes near others hears of them; each gets a delta (the robots that moved near
// it), the whole fleet and every robot's whole near list go out on the heartbeat alone.
TEST_F(NearRelayTest, EachRobotGetsTheRobotsNearItAtOnceAndTheWholeFleetOnTheHeartbeat) {
  auto b = listen("amr_b");
  auto c = listen("amr_c");
  ASSERT_TRUE(robot_->publish_pose({"amr_a", {0, 0, 0}, {}, 0.3, 5}).ok());
  ASSERT_TRUE(b->port->publish_pose({"amr_b", {2, 0, 0}, {}, 0.3, 5}).ok());
  ASSERT_TRUE(c->port->publish_pose({"amr_c", {10, 0, 0}, {}, 0.3, 5}).ok());
  handle_events();  // the clock stands: no heartbeat
  ASSERT_EQ(b->lists.size(), 1U);
  EXPECT_EQ(b->lists.back(), (std::vector<std::string>{"amr_a"})) << "amr_b came near amr_a";
  EXPECT_TRUE(c->lists.empty()) << "nobody near amr_c";
  // amr_c moves next to amr_b: both (and amr_a, 1 m from it) hear of it at once, and amr_c
  // hears of the two it came near, in one delta each.
  const std::size_t a_before = fleet_messages_;
  ASSERT_TRUE(c->port->publish_pose({"amr_c", {1, 0, 0}, {}, 0.3, 6}).ok());
  handle_events();
  ASSERT_EQ(b->lists.size(), 2U);
  EXPECT_EQ(b->lists.back(), (std::vector<std::string>{"amr_c"}));
  ASSERT_EQ(c->lists.size(), 1U);
  EXPECT_EQ(c->lists.back(), (std::vector<std::string>{"amr_a", "amr_b"}));
  EXPECT_GT(static_cast<std::size_t>(fleet_messages_), a_before);
  // amr_c leaves: the two it left hear of it once more; it comes near nobody.
  c->lists.clear();
  ASSERT_TRUE(c->port->publish_pose({"amr_c", {10, 0, 0}, {}, 0.3, 7}).ok());
  handle_events();
  ASSERT_EQ(b->lists.size(), 3U);
  EXPECT_EQ(b->lists.back(), (std::vector<std::string>{"amr_c"}));
  EXPECT_TRUE(c->lists.empty());
  // The heartbeat: the whole fleet on /multi_robot to every robot, and every near list.
  clock_.advance(core::from_seconds(0.1));
  node_->tick();
  bus_.pump();
  ASSERT_EQ(c->lists.size(), 2U);
  EXPECT_EQ(c->lists[0], (std::vector<std::string>{"amr_a", "amr_b", "amr_c"}));
  EXPECT_EQ(c->lists[1], (std::vector<std::string>{"amr_c"}));
  ASSERT_EQ(b->lists.size(), 5U);
  EXPECT_EQ(b->lists[4], (std::vector<std::string>{"amr_a", "amr_b"}));
}

// Poses that arrive together make one delta per robot; under relay_max_rate_hz the deltas
// wait for the cap's next slot (the loop wakes for it) and still go out as one.
class NearRelayCappedTest : public NearRelayTest {
 protected:
  void configure(traffic::TrafficConfig& c) override {
    NearRelayTest::configure(c);
    c.relay_max_rate_hz = 10.0;
    c.relay_rate_hz = 1.0;
  }
};

TEST_F(NearRelayCappedTest, DeltasCoalesceAndWaitForTheCap) {
  auto b = listen("amr_b");
  ASSERT_TRUE(robot_->publish_pose({"amr_a", {0, 0, 0}, {}, 0.3, 5}).ok());
  ASSERT_TRUE(b->port->publish_pose({"amr_b", {2, 0, 0}, {}, 0.3, 5}).ok());
  clock_.advance(core::from_seconds(0.1));
  handle_events();
  ASSERT_EQ(b->lists.size(), 1U) << "the cap's slot was free";
  const auto move_a = [&](std::int64_t stamp) {
    ASSERT_TRUE(
        robot_->publish_pose({"amr_a", {0.1 * static_cast<double>(stamp), 0, 0}, {}, 0.3, stamp})
            .ok());
  };
  move_a(6);
  move_a(7);
  handle_events();
  EXPECT_EQ(b->lists.size(), 1U) << "held by the cap";
  EXPECT_EQ(node_->idle_timeout(std::chrono::milliseconds(1000)), std::chrono::milliseconds(100));
  move_a(8);
  handle_events();
  clock_.advance(core::from_seconds(0.1));
  node_->tick();
  bus_.pump();
  ASSERT_EQ(b->lists.size(), 2U) << "three poses, one delta";
  EXPECT_EQ(b->lists.back(), (std::vector<std::string>{"amr_a"}));
}

// ticket_reply_per_robot: a reply goes to the robot it answers, on its own topic; the others
// do not read it.
class RepliesPerRobotTest : public ServerNodeTest {
 protected:
  void configure(traffic::TrafficConfig& c) override { c.ticket_reply_per_robot = true; }
};

TEST_F(RepliesPerRobotTest, OnlyTheRobotAskingReadsTheReply) {
  std::vector<traffic::TicketReply> others;
  auto other = std::move(bus_.make_robot_port("amr_b").value());
  comm::RobotHandlers h;
  h.on_ticket_reply = [&](const traffic::TicketReply& r) { others.push_back(r); };
  ASSERT_TRUE(other->start(h).ok());
  ASSERT_TRUE(
      robot_->send_ticket({"amr_a", {"narrow"}, traffic::TicketAction::reserve, 1, 1, 0}).ok());
  handle_events();
  ASSERT_EQ(replies_.size(), 1U);
  EXPECT_EQ(replies_[0].status, traffic::ReplyStatus::granted);
  EXPECT_TRUE(others.empty()) << "amr_b read a reply to amr_a";
}

/// A robot port that records what it reads, in order: "fleet" (a relayed list), "reply".
struct OrderWatcher {
  explicit OrderWatcher(comm::InProcessBus& bus)
      : port(std::move(bus.make_robot_port("amr_w").value())) {
    comm::RobotHandlers h;
    h.on_multi_robot = [this](const std::vector<comm::FleetEntry>&) { order.push_back("fleet"); };
    h.on_ticket_reply = [this](const traffic::TicketReply&) { order.push_back("reply"); };
    EXPECT_TRUE(port->start(h).ok());
  }
  std::unique_ptr<comm::RobotPort> port;
  std::vector<std::string> order;
};

// The server process handles a ticket ahead of poses already queued (set_tickets_first); the
// simulator's node keeps arrival order.
TEST_F(ServerNodeTest, WithTicketsFirstATicketOvertakesQueuedPoses) {
  for (const bool first : {false, true}) {
    node_->set_tickets_first(first);
    OrderWatcher watcher(bus_);
    auto& order = watcher.order;
    settle();
    order.clear();
    const std::int64_t base = first ? 100 : 10;
    for (std::int64_t i = 0; i < 3; ++i) {
      ASSERT_TRUE(robot_->publish_pose({"amr_a", {0, 0, 0}, {}, 0.3, base + i}).ok());
    }
    ASSERT_TRUE(
        robot_
            ->send_ticket(
                {"amr_a", {"narrow"}, traffic::TicketAction::reserve, 1, first ? 2U : 1U, 0})
            .ok());
    handle_events();
    ASSERT_EQ(order.size(), 4U);
    if (first) {
      EXPECT_EQ(order.front(), "reply");
    } else {
      EXPECT_EQ(order.back(), "reply");
    }
  }
}

// A ticket overtakes poses only, never a liveliness change that arrived before it (a robot's
// ticket must not be decided as if its loss, or its return, had not happened yet).
TEST_F(ServerNodeTest, ATicketDoesNotOvertakeALivelinessChange) {
  node_->set_tickets_first(true);
  OrderWatcher watcher(bus_);
  auto& order = watcher.order;
  settle();
  order.clear();
  // Queued in this order: pose, lost, alive again (its next pose's liveliness), pose, ticket.
  ASSERT_TRUE(robot_->publish_pose({"amr_a", {0, 0, 0}, {}, 0.3, 20}).ok());
  bus_.set_robot_alive("amr_a", false);
  ASSERT_TRUE(robot_->publish_pose({"amr_a", {0, 0, 0}, {}, 0.3, 21}).ok());
  ASSERT_TRUE(
      robot_->send_ticket({"amr_a", {"narrow"}, traffic::TicketAction::reserve, 1, 1, 0}).ok());
  handle_events();
  // FIFO would be fleet, fleet, reply; overtaking everything reply, fleet, fleet.
  EXPECT_EQ(order, (std::vector<std::string>{"fleet", "reply", "fleet"}));
}

TEST_F(ServerNodeTest, ReloadRepublishesChangesAndRejectsABadFile) {
  EXPECT_NE(node_->control("reload").find("nothing changed"), std::string::npos);
  dir_.write("regions.yaml",
             std::string(kRegions) + "- {id: lift, polygon: [[20, 0], [22, 0], [22, 2]]}\n");
  std::string r = node_->control("reload");
  EXPECT_EQ(r.rfind("ok", 0), 0U) << r;
  settle();
  ASSERT_TRUE(regions_);
  EXPECT_EQ(regions_->regions.size(), 3U);
  EXPECT_EQ(regions_->version, 2U);

  dir_.write("regions.yaml", "- {id: broken, polygon: [[0, 0], [1, 1]]}\n");
  r = node_->control("reload");
  EXPECT_EQ(r.rfind("error", 0), 0U) << r;
  EXPECT_NE(r.find("regions.yaml"), std::string::npos) << r;
  settle();
  EXPECT_EQ(regions_->regions.size(), 3U) << "the previous version stays published";
  EXPECT_EQ(regions_->version, 2U);
}

TEST_F(ServerNodeTest, OperatorReleaseAndBadRequests) {
  ASSERT_TRUE(
      robot_->send_ticket({"amr_a", {"dock"}, traffic::TicketAction::reserve, 1, 1, 0}).ok());
  settle();
  EXPECT_EQ(node_->control("release dock").rfind("ok", 0), 0U);
  settle();
  ASSERT_GE(replies_.size(), 2U);
  EXPECT_EQ(replies_.back().reason, traffic::ReplyReason::operator_release);
  EXPECT_EQ(node_->control("release dock").rfind("error", 0), 0U);
  EXPECT_EQ(node_->control("launch rockets").rfind("error", 0), 0U);
}

}  // namespace
}  // namespace amr

namespace amr {
namespace {

// The dashboard's release: only while the named robot still holds the region and is lost.
TEST_F(ServerNodeTest, ReleaseLostFreesOnlyARegionStillHeldByThatLostRobot) {
  // Inside dock: a lost holder keeps it (outside, the server frees it by itself).
  ASSERT_TRUE(robot_->publish_pose({"amr_a", {11.5, 0.5, 0}, {}, 0.3, 10}).ok());
  ASSERT_TRUE(
      robot_->send_ticket({"amr_a", {"dock"}, traffic::TicketAction::reserve, 1, 1, 0}).ok());
  settle();
  std::string r = node_->control("release-lost dock amr_a");
  EXPECT_EQ(r.rfind("error", 0), 0U) << "amr_a is alive: " << r;
  EXPECT_NE(r.find("held by amr_a now, not by lost amr_a"), std::string::npos) << r;
  EXPECT_EQ(node_->control("release-lost dock amr_b").rfind("error", 0), 0U);
  bus_.set_robot_alive("amr_a", false);
  settle();
  EXPECT_EQ(node_->control("release-lost dock amr_b").rfind("error", 0), 0U)
      << "held by lost amr_a, not amr_b";
  r = node_->control("release-lost dock amr_a");
  EXPECT_EQ(r.rfind("ok released dock", 0), 0U) << r;
  settle();
  EXPECT_EQ(replies_.back().reason, traffic::ReplyReason::operator_release);
  EXPECT_EQ(node_->control("release-lost dock amr_a").rfind("error", 0), 0U) << "now free";
}

}  // namespace
}  // namespace amr
