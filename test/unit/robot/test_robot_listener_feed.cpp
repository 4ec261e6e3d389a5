// amrd's cost-update path: with RobotThreads running the node, a fleet pose and a ticket grant
// that reach the robot's comm port are in the local costmap snapshot without a plan_cycle()
// in between (the listener feeds the layers, the event-driven CostmapRunner composes). The
// planning thread runs at 0.2 Hz, so an update that waited for the inbox drain would only
// show after the next planning cycle. Not timed tightly: the assertion is "no planning cycle
// ran between the message and the snapshot". Run under ThreadSanitizer in CI (THREADED).
#include <gtest/gtest.h>

#include <atomic>
#include <deque>
#include <mutex>
#include <thread>
#include <vector>

#include "amr/comm/inprocess_bus.hpp"
#include "amr/core/cost_values.hpp"
#include "amr/firmware_if/emulator/virtual_wheel_rig.hpp"
#include "amr/robot/robot_threads.hpp"
#include "room_map.hpp"

namespace amr::robot {
namespace {

using namespace std::chrono_literals;

using testing::room;

constexpr core::Vec2 kStart{1.0, 2.0};
constexpr core::Vec2 kRegionCentre{2.0, 2.0};  // 1 m ahead: the start is in its inflation region
constexpr core::Vec2 kOther{1.0, 3.0};         // where another robot shows up

core::Region region_ahead() {
  const std::vector<core::Vec2> square{{1.8, 1.8}, {2.2, 1.8}, {2.2, 2.2}, {1.8, 2.2}};
  return {"r1", *core::ConvexPolygon::from_points(square), 1.2, {}};
}

struct Rig {
  core::SteadyClock clock;
  config::RobotConfig config;
  firmware_if::emulator::VirtualWheelRig wheels{config.can, config.wheels, clock};
  std::unique_ptr<firmware_if::WheelModuleDriver> driver;
  comm::InProcessBus bus;
  std::unique_ptr<comm::ServerPort> server;
  std::unique_ptr<comm::RobotPort> port;
  RobotInbox inbox;
  comm::Grid8Sample map = room();
  std::mutex tickets_mutex;
  std::deque<traffic::Ticket> tickets;  // what the robot sent, as the server saw it

  Rig() {
    wheels.start(500us);
    firmware_if::DriverConfig dc = firmware_if::DriverConfig::from_config(config.can);
    dc.tpdo_deadline = 4ms;
    driver = std::make_unique<firmware_if::WheelModuleDriver>(wheels.master_port(), clock, dc);
    auto made_server = bus.make_server_port();
    server = std::move(*made_server);
    comm::ServerHandlers sh;
    sh.on_ticket = [this](const traffic::Ticket& t) {
      const std::lock_guard lock(tickets_mutex);
      tickets.push_back(t);
    };
    (void)server->start(std::move(sh));
    auto made_port = bus.make_robot_port("amr_a");
    port = std::move(*made_port);
    (void)port->start(inbox.handlers());
  }
  ~Rig() { wheels.stop(); }
  RobotNodeOptions options() const {
    RobotNodeOptions o;
    o.robot_id = "amr_a";
    o.initial_pose = {kStart.x, kStart.y, 0.0};
    o.layers = {"static", "inflation", "fleet", "region"};
    o.config = config;
    o.config.amcl.max_particles = 300;
    o.config.amcl.min_particles = 100;
    o.config.control.tpdo_miss_limit = 25;  // a busy (sanitized) machine, unprivileged threads
    return o;
  }
  std::optional<traffic::Ticket> first_ticket() {
    const std::lock_guard lock(tickets_mutex);
    if (tickets.empty()) {
      return std::nullopt;
    }
    return tickets.front();
  }
};

std::uint8_t local_cost(RobotNode& node, core::Vec2 at) {
  const auto snapshot = node.local_costmap().acquire();
  return snapshot->costs().value_at(at).value_or(0);
}

/// Polls until `done` holds; false after `timeout` (default 4 s, less than the 5 s planning
/// period).
template <class F>
bool wait_for(F done, std::chrono::milliseconds timeout = 4s) {
  for (auto waited = 0ms; waited < timeout; waited += 5ms) {
    if (done()) {
      return true;
    }
    std::this_thread::sleep_for(5ms);
  }
  return false;
}

TEST(RobotListenerFeed, AFleetPoseAndAGrantReachTheLocalSnapshotWithoutAPlanningCycle) {
  Rig rig;
  ASSERT_TRUE(rig.driver->boot().ok()) << rig.driver->boot_error().message;
  // The region definitions are latched: they wait in the inbox for the first planning cycle.
  ASSERT_TRUE(rig.server->publish_regions({{region_ahead()}, 1, 0}));
  (void)rig.bus.pump();
  RobotNode node(rig.options(), *rig.driver, *rig.port, rig.inbox, rig.map);
  std::atomic<int> plan_cycles{0};
  RobotThreads::Options to;
  to.planning_rate_hz = 0.2;
  to.after_plan = [&](core::Nanoseconds) { ++plan_cycles; };
  RobotThreads threads(node, to);
  threads.start();
  std::atomic<bool> stop{false};
  std::thread comm([&] {
    while (!stop) {
      (void)rig.bus.pump();
      std::this_thread::sleep_for(1ms);
    }
  });

  // The first planning cycle (after one period) applies the regions; the client, its centre
  // in the region's inflation region, asks for it.
  ASSERT_TRUE(wait_for([&] { return plan_cycles.load() >= 1; }, 8s));
  ASSERT_TRUE(wait_for([&] { return rig.first_ticket().has_value(); }));
  const traffic::Ticket reserve = *rig.first_ticket();
  EXPECT_EQ(reserve.action, traffic::TicketAction::reserve);
  ASSERT_TRUE(wait_for([&] { return local_cost(node, kRegionCentre) == core::kLethalCost; }))
      << "the region is lethal until granted";
  EXPECT_LT(local_cost(node, kOther), core::kInscribedCost);

  const int cycles_before = plan_cycles.load();
  traffic::TicketReply grant;
  grant.robot_id = reserve.robot_id;
  grant.region_ids = reserve.region_ids;
  grant.session = reserve.session;
  grant.seq = reserve.seq;
  grant.status = traffic::ReplyStatus::granted;
  ASSERT_TRUE(rig.server->publish_ticket_reply(grant));
  comm::FleetEntry other;
  other.pose.robot_id = "amr_b";
  other.pose.pose = {kOther.x, kOther.y, 0.0};
  other.pose.radius_m = 0.3;
  ASSERT_TRUE(rig.server->publish_multi_robot({other}, 0));

  const bool granted =
      wait_for([&] { return local_cost(node, kRegionCentre) < core::kInscribedCost; });
  const int cycles_at_grant = plan_cycles.load();
  const bool other_seen =
      wait_for([&] { return local_cost(node, kOther) >= core::kInscribedCost; });
  const int cycles_at_pose = plan_cycles.load();
  EXPECT_TRUE(granted);
  EXPECT_EQ(cycles_at_grant, cycles_before) << "the grant waited for a planning cycle";
  EXPECT_TRUE(other_seen);
  EXPECT_EQ(cycles_at_pose, cycles_before) << "the fleet pose waited for a planning cycle";

  threads.stop_planning();
  stop = true;
  comm.join();
  // After the stop the caller owns the client again: the listener's reply went through it.
  EXPECT_TRUE(node.region_client().may_enter("r1"));
  threads.stop_control();
}

}  // namespace
}  // namespace amr::robot
