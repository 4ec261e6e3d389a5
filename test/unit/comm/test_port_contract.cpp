// One contract, two implementations: the Fast DDS ports and the in-process bus must behave
// the same for everything the robots and the traffic server rely on.
#include <gtest/gtest.h>

#include <map>
#include <optional>
#include <vector>

#include "port_harness.hpp"

namespace amr::comm {
namespace {

using testing::PortHarness;

core::Region region(const std::string& id) {
  const std::vector<core::Vec2> pts{{0, 0}, {2, 0}, {2, 2}, {0, 2}};
  return core::Region{id, core::ConvexPolygon::from_points(pts).value(), 0.5, {{-1.0, 1.0}}};
}

Grid8Sample grid8(int w, int h, std::uint32_t version) {
  core::GridGeometry g;
  g.width = w;
  g.height = h;
  g.resolution_m = 0.05;
  g.origin = {-1.0, -2.0, 0.0};
  Grid8Sample s;
  s.grid = core::Grid<std::uint8_t>(g);
  for (std::size_t i = 0; i < s.grid.size(); ++i) {
    s.grid[i] = static_cast<std::uint8_t>((i * 31 + version) % 251);
  }
  s.version = version;
  s.stamp_ns = 1'000 + version;
  return s;
}

/// What a robot port received (guarded: DDS handlers run on listener threads).
struct RobotInbox {
  std::mutex m;
  std::optional<Grid8Sample> map, mask;
  std::optional<Grid16Sample> lane;
  std::optional<RegionsSample> regions;
  std::vector<std::vector<FleetEntry>> fleets;
  std::vector<traffic::TicketReply> replies;
  std::optional<std::vector<traffic::RegionStatus>> states;
  std::vector<bool> presence;
  std::vector<Rejection> rejected;

  RobotHandlers handlers() {
    RobotHandlers h;
    h.on_map = [this](const Grid8Sample& g) {
      std::lock_guard l(m);
      map = g;
    };
    h.on_prohibition_mask = [this](const Grid8Sample& g) {
      std::lock_guard l(m);
      mask = g;
    };
    h.on_lane_mask = [this](const Grid16Sample& g) {
      std::lock_guard l(m);
      lane = g;
    };
    h.on_regions = [this](const RegionsSample& r) {
      std::lock_guard l(m);
      regions = r;
    };
    h.on_multi_robot = [this](const std::vector<FleetEntry>& f) {
      std::lock_guard l(m);
      fleets.push_back(f);
    };
    h.on_ticket_reply = [this](const traffic::TicketReply& r) {
      std::lock_guard l(m);
      replies.push_back(r);
    };
    h.on_region_state = [this](const std::vector<traffic::RegionStatus>& s) {
      std::lock_guard l(m);
      states = s;
    };
    h.on_server_presence = [this](bool p) {
      std::lock_guard l(m);
      presence.push_back(p);
    };
    h.on_rejected = [this](const Rejection& r) {
      std::lock_guard l(m);
      rejected.push_back(r);
    };
    return h;
  }
  template <class F>
  auto with(F f) {
    std::lock_guard l(m);
    return f(*this);
  }
};

struct ServerInbox {
  std::mutex m;
  std::vector<RobotPoseSample> poses;
  std::vector<std::pair<std::string, bool>> liveliness;
  std::vector<traffic::Ticket> tickets;
  std::vector<Rejection> rejected;

  ServerHandlers handlers() {
    ServerHandlers h;
    h.on_pose = [this](const RobotPoseSample& p) {
      std::lock_guard l(m);
      poses.push_back(p);
    };
    h.on_robot_liveliness = [this](const std::string& id, bool alive) {
      std::lock_guard l(m);
      liveliness.emplace_back(id, alive);
    };
    h.on_ticket = [this](const traffic::Ticket& t) {
      std::lock_guard l(m);
      tickets.push_back(t);
    };
    h.on_rejected = [this](const Rejection& r) {
      std::lock_guard l(m);
      rejected.push_back(r);
    };
    return h;
  }
  template <class F>
  auto with(F f) {
    std::lock_guard l(m);
    return f(*this);
  }
};

class PortContract : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    if (GetParam() == "dds") {
      harness_ = std::make_unique<testing::DdsHarness>();
    } else {
      harness_ = std::make_unique<testing::InProcessHarness>();
    }
  }
  std::unique_ptr<PortHarness> harness_;
};

TEST_P(PortContract, LateJoinerReceivesLatchedMapsMasksRegionsAndState) {
  // Inboxes first: destroyed after the ports, whose listener threads write into them.
  ServerInbox sin;
  RobotInbox in;
  auto server = harness_->server();
  ASSERT_TRUE(server->start(sin.handlers()).ok());
  ASSERT_TRUE(server->publish_map(grid8(40, 30, 1)).ok());
  ASSERT_TRUE(server->publish_map(grid8(40, 30, 2)).ok());  // keep-last 1: only v2 matters
  ASSERT_TRUE(server->publish_prohibition_mask(grid8(20, 10, 7)).ok());
  Grid16Sample lane;
  lane.grid = core::Grid<std::uint16_t>(grid8(5, 4, 0).grid.geometry(), 65535);
  lane.grid[3] = 9000;
  lane.version = 3;
  ASSERT_TRUE(server->publish_lane_mask(lane).ok());
  ASSERT_TRUE(server->publish_regions({{region("narrow")}, 4, 5}).ok());
  traffic::RegionStatus st{"narrow", "amr_a", false, false, {"amr_b"}};
  ASSERT_TRUE(server->publish_region_state({st}, 9).ok());
  harness_->settle();

  auto robot = harness_->robot("amr_late");
  ASSERT_TRUE(robot->start(in.handlers()).ok());
  ASSERT_TRUE(harness_->eventually([&] {
    return in.with([](RobotInbox& i) {
      return i.map && i.map->version == 2 && i.mask && i.lane && i.regions && i.states;
    });
  }));
  in.with([&](RobotInbox& i) {
    EXPECT_EQ(i.map->grid.cells(), grid8(40, 30, 2).grid.cells());
    EXPECT_TRUE(i.map->grid.geometry().same_as(grid8(40, 30, 2).grid.geometry()));
    EXPECT_EQ(i.mask->version, 7U);
    EXPECT_EQ(i.lane->grid.cells(), lane.grid.cells());
    ASSERT_EQ(i.regions->regions.size(), 1U);
    EXPECT_EQ(i.regions->regions[0].id, "narrow");
    EXPECT_EQ(i.regions->regions[0].hull.vertices().size(), 4U);
    EXPECT_DOUBLE_EQ(i.regions->regions[0].margin_m, 0.5);
    EXPECT_EQ(i.regions->regions[0].wait_points.size(), 1U);
    EXPECT_EQ(*i.states, std::vector<traffic::RegionStatus>{st});
    EXPECT_TRUE(i.rejected.empty());
  });
  EXPECT_TRUE(harness_->eventually([&] {
    return in.with([](RobotInbox& i) { return !i.presence.empty() && i.presence.back(); });
  }));
}

TEST_P(PortContract, PosesTicketsAndRepliesFlow) {
  // Inboxes first: destroyed after the ports, whose listener threads write into them.
  ServerInbox sin;
  RobotInbox in;
  auto server = harness_->server();
  ASSERT_TRUE(server->start(sin.handlers()).ok());
  ASSERT_TRUE(server->watch_robot("amr_a").ok());
  auto robot = harness_->robot("amr_a");
  ASSERT_TRUE(robot->start(in.handlers()).ok());
  harness_->settle();

  RobotPoseSample pose{"amr_a", {1.0, 2.0, 0.5}, {0.3, 0.1}, 0.35, 42};
  ASSERT_TRUE(harness_->eventually([&] {
    (void)robot->publish_pose(pose);  // best effort: repeat until it arrives
    return sin.with([](ServerInbox& s) { return !s.poses.empty(); });
  }));
  sin.with([&](ServerInbox& s) {
    EXPECT_EQ(s.poses.back().pose, pose.pose);
    EXPECT_EQ(s.poses.back().twist, pose.twist);
    EXPECT_DOUBLE_EQ(s.poses.back().radius_m, 0.35);
    EXPECT_EQ(s.poses.back().stamp_ns, 42);
  });
  EXPECT_TRUE(harness_->eventually([&] {
    return sin.with([](ServerInbox& s) {
      return !s.liveliness.empty() &&
             s.liveliness.back() == std::pair<std::string, bool>{"amr_a", true};
    });
  }));

  traffic::Ticket t{"amr_a", {"narrow", "dock"}, traffic::TicketAction::reserve, 5, 6, 3};
  ASSERT_TRUE(robot->send_ticket(t).ok());
  ASSERT_TRUE(harness_->eventually(
      [&] { return sin.with([](ServerInbox& s) { return !s.tickets.empty(); }); }));
  sin.with([&](ServerInbox& s) {
    EXPECT_EQ(s.tickets[0].robot_id, "amr_a");
    EXPECT_EQ(s.tickets[0].region_ids, t.region_ids);
    EXPECT_EQ(s.tickets[0].action, traffic::TicketAction::reserve);
    EXPECT_EQ(s.tickets[0].session, 5U);
    EXPECT_EQ(s.tickets[0].seq, 6U);
    EXPECT_EQ(s.tickets[0].priority, 3);
  });

  traffic::TicketReply reply{
      "amr_a", {"narrow"}, 5, 6, traffic::ReplyStatus::queued, traffic::ReplyReason::none,
      2,       "place 2"};
  ASSERT_TRUE(server->publish_ticket_reply(reply).ok());
  std::vector<FleetEntry> fleet{{pose, true}, {{"amr_b", {5, 5, 0}, {}, 0.3, 1}, false}};
  ASSERT_TRUE(harness_->eventually([&] {
    (void)server->publish_multi_robot(fleet, 77);
    return in.with([](RobotInbox& i) { return !i.replies.empty() && !i.fleets.empty(); });
  }));
  in.with([&](RobotInbox& i) {
    EXPECT_EQ(i.replies[0].status, traffic::ReplyStatus::queued);
    EXPECT_EQ(i.replies[0].queue_place, 2U);
    EXPECT_EQ(i.replies[0].detail, "place 2");
    ASSERT_EQ(i.fleets.back().size(), 2U);
    EXPECT_FALSE(i.fleets.back()[1].alive);
    EXPECT_EQ(i.fleets.back()[1].pose.robot_id, "amr_b");
  });
}

TEST_P(PortContract, InvalidSamplesAreRefusedAtTheSenderAndNothingIsLost) {
  // Inboxes first: destroyed after the ports, whose listener threads write into them.
  ServerInbox sin;
  RobotInbox in;
  auto server = harness_->server();
  ASSERT_TRUE(server->start(sin.handlers()).ok());
  ASSERT_TRUE(server->watch_robot("amr_a").ok());
  auto robot = harness_->robot("amr_a");
  ASSERT_TRUE(robot->start(in.handlers()).ok());
  ASSERT_TRUE(server->publish_map(grid8(10, 10, 1)).ok());

  RobotPoseSample nan_pose{"amr_a", {std::nan(""), 0.0, 0.0}, {}, 0.3, 1};
  const auto s = robot->publish_pose(nan_pose);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("non-finite"), std::string::npos) << s.error().message;
  EXPECT_FALSE(robot->publish_pose({"amr_b", {}, {}, 0.3, 1}).ok()) << "not its own id";
  Grid8Sample bad = grid8(10, 10, 2);
  bad.grid.cells().pop_back();
  EXPECT_FALSE(server->publish_map(bad).ok());
  EXPECT_FALSE(robot->send_ticket({"amr a", {"x"}, traffic::TicketAction::reserve, 1, 1, 0}).ok());

  ASSERT_TRUE(harness_->eventually(
      [&] { return in.with([](RobotInbox& i) { return i.map.has_value(); }); }));
  in.with([](RobotInbox& i) { EXPECT_EQ(i.map->version, 1U); });
}

TEST_P(PortContract, RobotGoingAwayIsReportedLost) {
  // Inboxes first: destroyed after the ports, whose listener threads write into them.
  ServerInbox sin;
  RobotInbox in;
  auto server = harness_->server();
  ASSERT_TRUE(server->start(sin.handlers()).ok());
  ASSERT_TRUE(server->watch_robot("amr_a").ok());
  auto robot = harness_->robot("amr_a");
  ASSERT_TRUE(robot->start(in.handlers()).ok());
  ASSERT_TRUE(harness_->eventually([&] {
    (void)robot->publish_pose({"amr_a", {1, 1, 0}, {}, 0.3, 1});
    return sin.with([](ServerInbox& s) { return !s.liveliness.empty(); });
  }));
  robot.reset();
  EXPECT_TRUE(harness_->eventually([&] {
    return sin.with([](ServerInbox& s) {
      return s.liveliness.back() == std::pair<std::string, bool>{"amr_a", false};
    });
  }));
}

TEST_P(PortContract, ServerRestartIsSeenByRobots) {
  // Inboxes first: destroyed after the ports, whose listener threads write into them.
  ServerInbox sin;
  RobotInbox in;
  auto robot = harness_->robot("amr_a");
  ASSERT_TRUE(robot->start(in.handlers()).ok());
  auto server = harness_->server();
  ASSERT_TRUE(server->start(sin.handlers()).ok());
  ASSERT_TRUE(server->publish_region_state({}, 1).ok());
  ASSERT_TRUE(harness_->eventually([&] {
    return in.with([](RobotInbox& i) { return i.presence == std::vector<bool>{true}; });
  }));
  server.reset();
  ASSERT_TRUE(harness_->eventually([&] {
    return in.with([](RobotInbox& i) { return i.presence == std::vector<bool>{true, false}; });
  }));
  server = harness_->server();
  ASSERT_TRUE(server->start(sin.handlers()).ok());
  EXPECT_TRUE(harness_->eventually([&] {
    return in.with([](RobotInbox& i) {
      return i.presence == std::vector<bool>{true, false, true};
    });
  }));
}

TEST_P(PortContract, LargeMaskArrivesIntact) {
  // Inboxes first: destroyed after the ports, whose listener threads write into them.
  ServerInbox sin;
  RobotInbox in;
#if defined(__SANITIZE_THREAD__)
  if (GetParam() == "dds") {
    // 4 MB through uninstrumented Fast DDS under TSan takes minutes; it is a throughput case,
    // covered by the release and ASan runs and by the multi-process integration test.
    GTEST_SKIP() << "too slow under ThreadSanitizer";
  }
#endif
  auto server = harness_->server();
  ASSERT_TRUE(server->start(sin.handlers()).ok());
  const Grid8Sample big = grid8(2000, 2000, 9);  // 4 MB
  ASSERT_TRUE(server->publish_prohibition_mask(big).ok());
  auto robot = harness_->robot("amr_a");
  ASSERT_TRUE(robot->start(in.handlers()).ok());
  ASSERT_TRUE(harness_->eventually(
      [&] { return in.with([](RobotInbox& i) { return i.mask.has_value(); }); }));
  in.with([&](RobotInbox& i) {
    EXPECT_EQ(i.mask->version, 9U);
    EXPECT_EQ(i.mask->grid.width(), 2000);
    EXPECT_TRUE(i.mask->grid.cells() == big.grid.cells());
  });
}

INSTANTIATE_TEST_SUITE_P(Implementations, PortContract, ::testing::Values("inproc", "dds"),
                         [](const auto& param_info) { return param_info.param; });

}  // namespace
}  // namespace amr::comm
