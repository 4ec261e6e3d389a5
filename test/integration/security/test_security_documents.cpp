// Governance and permissions generated from the comm topic table, the ticket identity rule,
// and the errors of a secure profile with a missing keystore.
#include <gtest/gtest.h>

#include <algorithm>
#include "amr/comm/participant.hpp"
#include "amr/comm/security.hpp"
#include "amr/config/comm_config.hpp"
#include "amr/config/config_error.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "amr/traffic/ticket_identity.hpp"
#include "amr/traffic/traffic_config.hpp"

namespace amr {
namespace {

std::size_t count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) {
    ++n;
  }
  return n;
}

TEST(SecurityDocuments, GovernanceHasARuleForEveryTopicAndDeniesTheRest) {
  const std::string g = comm::governance_xml();
  for (const auto& row : comm::secure_topic_table()) {
    const std::string expr =
        comm::per_robot(row.topic) ? comm::dds_name(row.topic, "*") : comm::dds_name(row.topic);
    EXPECT_NE(g.find("<topic_expression>" + expr + "</topic_expression>"), std::string::npos)
        << expr;
  }
  EXPECT_EQ(comm::secure_topic_table().size(), 30U) << "a topic is missing";
  // The ROS 2 face: its names, and where our own map moves while it is on.
  for (const char* expr : {"rt/amr/map", "rt/map", "rt/keepout_filter_mask", "rt/traffic/regions",
                           "rt/*/local_costmap/costmap", "rt/*/amcl_pose", "rt/*/odom", "rt/tf",
                           "rt/tf_static", "rt/*/scan", "rt/*/goal_pose", "rt/*/initialpose"}) {
    EXPECT_EQ(count(g, std::string("<topic_expression>") + expr + "</topic_expression>"), 1U)
        << expr;
  }
  const auto goal_pose = g.find("<topic_expression>rt/*/goal_pose</topic_expression>");
  EXPECT_NE(g.substr(goal_pose, 600).find("<data_protection_kind>ENCRYPT"), std::string::npos)
      << "a goal is a command: encrypted";
  EXPECT_EQ(g.find("amr_latency_probe/odom"), std::string::npos) << "probes: our topics only";
  EXPECT_NE(g.find("<topic_expression>rt/*/fleet</topic_expression>"), std::string::npos);
  const auto own = g.find("<topic_expression>rt/*/ticket_reply</topic_expression>");
  ASSERT_NE(own, std::string::npos);
  EXPECT_NE(g.substr(own, 600).find("<data_protection_kind>ENCRYPT"), std::string::npos)
      << "a reply decides who may enter: encrypted like /ticket_reply";
  EXPECT_EQ(count(g, "<topic_expression>rt/amr_latency_probe/ticket_reply</topic_expression>"), 1U)
      << "one probe rule for the two reply topics";
  EXPECT_NE(g.find("<allow_unauthenticated_participants>false"), std::string::npos);
  EXPECT_NE(g.find("<topic_expression>*</topic_expression>"), std::string::npos);
  EXPECT_EQ(count(g, "<enable_write_access_control>true"), count(g, "<topic_rule>"));
  // Tickets are encrypted, poses signed.
  const auto ticket = g.find("<topic_expression>rt/ticket</topic_expression>");
  EXPECT_NE(g.substr(ticket, 600).find("<data_protection_kind>ENCRYPT"), std::string::npos);
  const auto pose = g.find("<topic_expression>rt/*/pose</topic_expression>");
  EXPECT_NE(g.substr(pose, 600).find("<metadata_protection_kind>SIGN"), std::string::npos);
}

TEST(SecurityDocuments, RobotMayWriteOnlyItsPoseAndTicketsServerTheRest) {
  const comm::GrantValidity v{1'700'000'000, 1'800'000'000};
  const std::string r = comm::robot_permissions_xml("CN=amr_a,O=AMR Site", "amr_a", v);
  const auto publish = r.substr(r.find("<publish>"), r.find("</publish>") - r.find("<publish>"));
  EXPECT_NE(publish.find("<topic>rt/amr_a/pose</topic>"), std::string::npos) << publish;
  EXPECT_NE(publish.find("<topic>rt/ticket</topic>"), std::string::npos) << publish;
  // The ROS 2 face: its own costmaps, poses, odometry and /tf; its inputs, which ROS 2 nodes on
  // the robot write under its identity (lidar driver, static transforms, goals).
  for (const char* t : {"rt/amr_a/local_costmap/costmap", "rt/amr_a/global_costmap/costmap",
                        "rt/amr_a/amcl_pose", "rt/amr_a/odom", "rt/tf", "rt/tf_static",
                        "rt/amr_a/scan", "rt/amr_a/goal_pose", "rt/amr_a/initialpose"}) {
    EXPECT_NE(publish.find(std::string("<topic>") + t + "</topic>"), std::string::npos) << t;
  }
  // amrd's operator side: its status and plan; its goal and our own scan (both names: the face
  // moves the scan) from what runs on the robot under its identity.
  for (const char* t : {"rt/amr_a/status", "rt/amr_a/plan", "rt/amr_a/goal", "rt/amr/amr_a/scan"}) {
    EXPECT_NE(publish.find(std::string("<topic>") + t + "</topic>"), std::string::npos) << t;
  }
  EXPECT_EQ(count(publish, "<topic>"), 15U) << publish;
  EXPECT_EQ(publish.find("rt/*"), std::string::npos) << "never another robot's topics";
  EXPECT_NE(r.find("<subject_name>CN=amr_a,O=AMR Site</subject_name>"), std::string::npos);
  EXPECT_NE(r.find("<not_before>2023-11-14T22:13:20</not_before>"), std::string::npos) << r;
  EXPECT_NE(r.find("<default>DENY</default>"), std::string::npos);
  // Its own near list (relay_radius_m), no other robot's.
  const auto subscribe =
      r.substr(r.find("<subscribe>"), r.find("</subscribe>") - r.find("<subscribe>"));
  EXPECT_NE(subscribe.find("<topic>rt/amr_a/fleet</topic>"), std::string::npos) << subscribe;
  EXPECT_EQ(subscribe.find("rt/*/fleet"), std::string::npos) << subscribe;
  // And its own replies (ticket_reply_per_robot), no other robot's.
  EXPECT_NE(subscribe.find("<topic>rt/amr_a/ticket_reply</topic>"), std::string::npos) << subscribe;
  EXPECT_EQ(subscribe.find("rt/*/ticket_reply"), std::string::npos) << subscribe;
  for (const char* t : {"rt/map", "rt/amr/map", "rt/keepout_filter_mask", "rt/lane_filter_info",
                        "rt/traffic/regions", "rt/amr_a/scan", "rt/tf_static", "rt/amr_a/goal_pose",
                        "rt/amr_a/initialpose"}) {
    EXPECT_NE(subscribe.find(std::string("<topic>") + t + "</topic>"), std::string::npos) << t;
  }

  const std::string s = comm::server_permissions_xml("CN=amr_traffic_server,O=AMR Site", v);
  const auto sp = s.substr(s.find("<publish>"), s.find("</publish>") - s.find("<publish>"));
  for (const char* t :
       {"rt/map", "rt/prohibition_mask", "rt/lane_mask", "rt/regions", "rt/multi_robot",
        "rt/*/fleet", "rt/ticket_reply", "rt/*/ticket_reply", "rt/region_state", "rt/amr/map",
        "rt/keepout_filter_mask", "rt/keepout_filter_info", "rt/lane_filter_mask",
        "rt/lane_filter_info", "rt/traffic/regions"}) {
    EXPECT_NE(sp.find(std::string("<topic>") + t + "</topic>"), std::string::npos) << t;
  }
  EXPECT_EQ(sp.find("<topic>rt/ticket</topic>"), std::string::npos);
  EXPECT_EQ(sp.find("pose"), std::string::npos);
  EXPECT_EQ(s.find("costmap"), std::string::npos) << "a robot's ROS 2 outputs are not the server's";
  EXPECT_EQ(s.find("status"), std::string::npos) << "operators read status, not the server";
  EXPECT_EQ(s.find("scan"), std::string::npos);
  EXPECT_NE(s.find("<subject_name>CN=amr_traffic_server"), std::string::npos);
}

TEST(TicketIdentity, CommonNameInEverySpelling) {
  EXPECT_EQ(traffic::common_name("CN=amr_a,O=AMR Site"), "amr_a");
  EXPECT_EQ(traffic::common_name("/O=AMR Site/CN=amr_b"), "amr_b");
  EXPECT_EQ(traffic::common_name("O = AMR Site, CN = amr_c"), "amr_c");
  EXPECT_EQ(traffic::common_name("O=CNx Site"), "");
  EXPECT_EQ(traffic::common_name(""), "");
}

TEST(TicketIdentity, OnlyTheRobotsOwnCertificateMaySendItsTickets) {
  traffic::Ticket t;
  t.robot_id = "amr_b";
  t.seq = 7;
  EXPECT_TRUE(traffic::check_ticket_identity(t, "CN=amr_b,O=AMR Site").ok());
  const auto forged = traffic::check_ticket_identity(t, "CN=amr_a,O=AMR Site");
  ASSERT_FALSE(forged.ok());
  EXPECT_NE(forged.error().message.find("ticket of \"amr_b\" seq 7 written by identity "
                                        "\"CN=amr_a,O=AMR Site\""),
            std::string::npos)
      << forged.error().message;
  EXPECT_FALSE(traffic::check_ticket_identity(t, "").ok());
  EXPECT_FALSE(traffic::check_ticket_identity(t, "O=AMR Site").ok());
  EXPECT_FALSE(traffic::check_ticket_identity(t, "CN=amr_bb,O=AMR Site").ok());
}

TEST(SecureProfile, MissingKeystoreFilesNameTheFieldAndTheFix) {
  test_support::TempDir dir;
  config::CommConfig c;
  c.secure = true;
  c.keystore = dir.path().string();
  auto q = comm::participant_qos(c, "amr_a");
  ASSERT_FALSE(q.ok());
  EXPECT_NE(q.error().message.find("comm.keystore"), std::string::npos) << q.error().message;
  EXPECT_NE(q.error().message.find("amr keystore init"), std::string::npos) << q.error().message;
  c.keystore.clear();
  q = comm::participant_qos(c, "amr_a");
  ASSERT_FALSE(q.ok());
  EXPECT_NE(q.error().message.find("comm.keystore"), std::string::npos) << q.error().message;
}

TEST(SecureProfile, YamlSwitchIsOffByDefaultAndNeedsAKeystore) {
  test_support::TempDir dir;
  EXPECT_FALSE(config::CommConfig{}.secure);
  const auto file = dir.write("traffic.yaml", "comm: {domain_id: 3, secure: true}\n");
  try {
    (void)traffic::load_traffic_config(file);
    FAIL() << "secure without keystore accepted";
  } catch (const config::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("traffic.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("comm.keystore"), std::string::npos) << what;
  }
}

TEST(SecureProfile, PlainProfileHasNoSecurityProperties) {
  config::CommConfig c;
  auto q = comm::participant_qos(c, "amr_a");
  ASSERT_TRUE(q.ok());
  EXPECT_TRUE(q->properties().properties().empty() ||
              std::none_of(q->properties().properties().begin(), q->properties().properties().end(),
                           [](const auto& p) { return p.name().rfind("dds.sec.", 0) == 0; }));
}

}  // namespace
}  // namespace amr
