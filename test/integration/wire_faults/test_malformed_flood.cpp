// Malformed samples on every topic the traffic server and amrd read, over real Fast DDS
// between real processes: this process writes raw bytes under the real type names (a foreign
// DDS client or a broken robot), 10,000 per topic; then both must still answer correctly (a
// valid ticket is GRANTED, amrd takes a goal and reports its pose) and report what they
// dropped, per topic, in their status. Before issue 17 the first sample behind an XCDR2
// header (`00 07`) killed amr-traffic-server (uncaught BadParamException). Domains 220-231.
#include <gtest/gtest.h>

#include <cctype>
#include <chrono>
#include <map>
#include <mutex>
#include <random>
#include <thread>

#include "amr/comm/dds_ports.hpp"
#include "amr/comm/robot_ops.hpp"
#include "amr/msg/amr_msgsPubSubTypes.h"
#include "amr/test_support/gate_room.hpp"
#include "amr/test_support/netns.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "child_process.hpp"
#include "flood_fixture.hpp"
#include "server_process.hpp"

namespace amr {
namespace {

using namespace std::chrono_literals;
using namespace flood;

/// Well-formed tickets with an unknown action, decoded and then rejected by the converter.
constexpr int kBadEnumTickets = 50;

std::vector<Target> server_targets() {
  msg::Ticket t;
  t.robot_id("probe");
  t.region_ids({"gate"});
  t.session(1);
  t.seq(1);
  msg::RobotPose p;
  p.robot_id("amr_a");
  p.x_m(5.0);
  p.y_m(1.5);
  p.radius_m(0.3);
  return {{comm::Topic::ticket, "", "amr::msg::Ticket", test::serialized<msg::TicketPubSubType>(t)},
          {comm::Topic::pose, "amr_a", "amr::msg::RobotPose",
           test::serialized<msg::RobotPosePubSubType>(p)}};
}

std::vector<Target> amrd_targets() {
  msg::Grid8 g;
  g.frame_id("map");
  g.geometry().width(2);
  g.geometry().height(2);
  g.geometry().resolution_m(0.05);
  g.data({0, 0, 0, 0});
  msg::Grid16 l;
  l.frame_id("map");
  l.geometry() = g.geometry();
  l.data({0, 0, 0, 0});
  msg::RegionList r;
  msg::RegionDef d;
  d.id("gate");
  d.vertices().resize(3);
  r.regions({d});
  msg::MultiRobot m;
  m.robots().resize(1);
  msg::TicketReply reply;
  reply.robot_id("amr_a");
  reply.region_ids({"gate"});
  reply.reason("none");
  msg::RegionStateList s;
  s.regions().resize(1);
  msg::Goal goal;
  goal.robot_id("amr_a");
  goal.seq(1);
  msg::LaserScan scan;
  scan.ranges_m({1.0F, 2.0F});
  const auto g8 = test::serialized<msg::Grid8PubSubType>(g);
  return {
      {comm::Topic::map, "", "amr::msg::Grid8", g8},
      {comm::Topic::prohibition_mask, "", "amr::msg::Grid8", g8},
      {comm::Topic::lane_mask, "", "amr::msg::Grid16", test::serialized<msg::Grid16PubSubType>(l)},
      {comm::Topic::regions, "", "amr::msg::RegionList",
       test::serialized<msg::RegionListPubSubType>(r)},
      {comm::Topic::multi_robot, "", "amr::msg::MultiRobot",
       test::serialized<msg::MultiRobotPubSubType>(m)},
      {comm::Topic::ticket_reply, "", "amr::msg::TicketReply",
       test::serialized<msg::TicketReplyPubSubType>(reply)},
      {comm::Topic::fleet, "amr_a", "amr::msg::MultiRobot",
       test::serialized<msg::MultiRobotPubSubType>(m)},
      {comm::Topic::own_ticket_reply, "amr_a", "amr::msg::TicketReply",
       test::serialized<msg::TicketReplyPubSubType>(reply)},
      {comm::Topic::region_state, "", "amr::msg::RegionStateList",
       test::serialized<msg::RegionStateListPubSubType>(s)},
      {comm::Topic::goal, "amr_a", "amr::msg::Goal", test::serialized<msg::GoalPubSubType>(goal)},
      {comm::Topic::scan, "amr_a", "amr::msg::LaserScan",
       test::serialized<msg::LaserScanPubSubType>(scan)}};
}

TEST_F(MalformedFlood, ServerAndAmrdDropEveryMalformedSampleAndStillAnswer) {
  auto server =
      test::start_traffic_server(AMR_TRAFFIC_SERVER, dir_.path() / "traffic.yaml", socket_, 15s);
  auto amrd = start_amrd();
  ASSERT_FALSE(HasFailure());

  auto targets = server_targets();
  for (auto& t : amrd_targets()) {
    targets.push_back(std::move(t));
  }
  const auto written = flood(targets);
  for (const auto& t : targets) {
    EXPECT_EQ(written.at(comm::dds_name(t.topic, t.robot)), kSamplesPerTopic)
        << comm::dds_name(t.topic, t.robot);
  }
  // Well-formed tickets with an unknown action: decoded, then rejected by the converter.
  {
    auto raw = comm::Participant::create(comm_, "bad_enum_writer").value();
    test::RawWriter w(raw, comm::Topic::ticket, "amr::msg::Ticket");
    ASSERT_TRUE(eventually([&] { return w.matched() > 0; }, 15s));
    msg::Ticket t;
    t.robot_id("probe");
    t.region_ids({"gate"});
    t.action(static_cast<msg::TicketAction>(7));
    // Fewer than the reader's keep-last depth (64): a burst beyond it is replaced in the
    // history before a server busy with the flood (ASan, a loaded host) takes it.
    for (int i = 0; i < kBadEnumTickets; ++i) {
      t.seq(static_cast<std::uint64_t>(i + 1));
      ASSERT_TRUE(w.write(test::serialized<msg::TicketPubSubType>(t)));
    }
    w.wait_acknowledged(5000ms);
  }

  // The server is alive, counted per topic what it dropped, and still grants a valid ticket.
  std::string rejected = "/ticket  rejected=";
  rejected.append(std::to_string(kBadEnumTickets));
  std::string status;
  ASSERT_TRUE(eventually(
      [&] {
        status = test::control_status(socket_);
        return server_malformed(status, "rt/ticket") > 0 &&
               server_malformed(status, "rt/amr_a/pose") > 0 &&
               status.find(rejected) != std::string::npos;
      },
      30s))
      << status << joined(*server);
  std::printf("server: rt/ticket malformed=%lld, rt/amr_a/pose malformed=%lld (of %zu each)\n",
              server_malformed(status, "rt/ticket"), server_malformed(status, "rt/amr_a/pose"),
              kSamplesPerTopic);
  EXPECT_EQ(server_malformed(status, "rt/ticket"), static_cast<long long>(kSamplesPerTopic))
      << "reliable: every malformed ticket reaches the reader and is counted\n"
      << status;

  auto probe = std::move(comm::make_dds_robot_port(comm_, "probe").value());
  std::mutex m;
  std::vector<traffic::TicketReply> replies;
  comm::RobotHandlers h;
  h.on_ticket_reply = [&](const traffic::TicketReply& r) {
    std::lock_guard lock(m);
    replies.push_back(r);
  };
  ASSERT_TRUE(probe->start(h).ok());
  traffic::Ticket ticket{"probe", {"gate"}, traffic::TicketAction::reserve, 5, 1, 0};
  bool granted = false;
  ASSERT_TRUE(eventually(
      [&] {
        (void)probe->send_ticket(ticket);
        ++ticket.seq;
        std::lock_guard lock(m);
        for (const auto& r : replies) {
          granted = granted || (r.robot_id == "probe" && r.status == traffic::ReplyStatus::granted);
        }
        return granted;
      },
      15s))
      << test::control_status(socket_);

  // amrd is alive: it takes a goal and reports its pose, and its status names what it dropped.
  const std::string summary = amrd_alive_and_dropped(*amrd, 77);
  ASSERT_FALSE(summary.empty());
  std::printf("amrd status malformed: %s\n", summary.c_str());
  for (const auto& t : amrd_targets()) {
    const std::string name = comm::dds_name(t.topic, t.robot);
    EXPECT_GT(status_malformed(summary, name), 0) << name << " not counted in: " << summary;
  }
  for (const auto& t : {comm::Topic::ticket_reply, comm::Topic::own_ticket_reply,
                        comm::Topic::region_state, comm::Topic::goal}) {
    const std::string name = comm::dds_name(t, comm::per_robot(t) ? "amr_a" : "");
    EXPECT_EQ(status_malformed(summary, name), static_cast<long long>(kSamplesPerTopic))
        << "reliable: every malformed sample reaches the reader: " << summary;
  }
  // The logs are rate-limited: a few lines per topic, not one per sample.
  std::size_t lines = 0;
  for (const auto& l : amrd->lines()) {
    lines += l.find("undecodable") != std::string::npos ? 1 : 0;
  }
  std::printf("amrd: %zu undecodable-sample log lines for %zu dropped samples\n", lines,
              amrd_targets().size() * kSamplesPerTopic);
  EXPECT_LT(lines, amrd_targets().size() * 12U) << "undecodable-sample log lines: " << lines;
  EXPECT_EQ(amrd->signal_and_wait(SIGINT, 20s), 0) << joined(*amrd);
}

}  // namespace
}  // namespace amr

int main(int argc, char** argv) {
  if (const int rc = amr::test_support::rerun_in_private_netns(argc, argv); rc >= 0) {
    return rc;
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
