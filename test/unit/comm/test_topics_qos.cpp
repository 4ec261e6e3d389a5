#include <gtest/gtest.h>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include "amr/comm/participant.hpp"
#include "amr/comm/qos.hpp"
#include "amr/comm/topics.hpp"
#include "amr/msg/amr_msgsPubSubTypes.h"
#include "amr/msg/ros2_msgsPubSubTypes.h"

namespace amr::comm {
namespace {

TEST(Topics, Ros2NameMapping) {
  EXPECT_EQ(dds_name(Topic::map), "rt/map");
  EXPECT_EQ(dds_name(Topic::pose, "amr_a"), "rt/amr_a/pose");
  EXPECT_EQ(ros_name(Topic::region_state), "/region_state");
  EXPECT_EQ(dds_name(Topic::ticket_reply), "rt/ticket_reply");
  EXPECT_EQ(dds_name(Topic::own_ticket_reply, "amr_a"), "rt/amr_a/ticket_reply");
  EXPECT_EQ(dds_name(Topic::fleet, "amr_a"), "rt/amr_a/fleet");
  EXPECT_TRUE(per_robot(Topic::own_ticket_reply));
  EXPECT_TRUE(valid_robot_id("amr_a1"));
  EXPECT_FALSE(valid_robot_id("1amr"));
  EXPECT_FALSE(valid_robot_id("amr/a"));
  EXPECT_FALSE(valid_robot_id(""));
}

TEST(Topics, Ros2FaceNamesFollowDesign) {
  // Server topics at the namespace given (the root by default), robot topics in its own.
  EXPECT_EQ(dds_name(Topic::ros_map, ""), "rt/map");
  EXPECT_EQ(dds_name(Topic::ros_map, "site"), "rt/site/map");
  EXPECT_EQ(dds_name(Topic::ros_keepout_mask, ""), "rt/keepout_filter_mask");
  EXPECT_EQ(dds_name(Topic::ros_keepout_info, ""), "rt/keepout_filter_info");
  EXPECT_EQ(dds_name(Topic::ros_lane_mask, ""), "rt/lane_filter_mask");
  EXPECT_EQ(dds_name(Topic::ros_lane_info, ""), "rt/lane_filter_info");
  EXPECT_EQ(dds_name(Topic::ros_regions, ""), "rt/traffic/regions");
  EXPECT_EQ(dds_name(Topic::ros_local_costmap, "amr_a"), "rt/amr_a/local_costmap/costmap");
  EXPECT_EQ(dds_name(Topic::ros_global_costmap, "amr_a"), "rt/amr_a/global_costmap/costmap");
  EXPECT_EQ(dds_name(Topic::ros_amcl_pose, "amr_a"), "rt/amr_a/amcl_pose");
  EXPECT_EQ(dds_name(Topic::ros_odom, "site/amr_a"), "rt/site/amr_a/odom");
  EXPECT_EQ(dds_name(Topic::ros_scan, "amr_a"), "rt/amr_a/scan");
  EXPECT_EQ(dds_name(Topic::ros_goal_pose, "amr_a"), "rt/amr_a/goal_pose");
  EXPECT_EQ(dds_name(Topic::ros_initialpose, "amr_a"), "rt/amr_a/initialpose");
  // tf2 and rviz2 look for /tf and /tf_static at the root, whatever the namespace.
  EXPECT_EQ(dds_name(Topic::ros_tf, "amr_a"), "rt/tf");
  EXPECT_EQ(dds_name(Topic::ros_tf_static, "amr_a"), "rt/tf_static");
  // One name never carries two types: with the face on, our own map and scan move.
  EXPECT_EQ(dds_name(Topic::map, "", true), "rt/amr/map");
  EXPECT_EQ(dds_name(Topic::scan, "amr_a", true), "rt/amr/amr_a/scan");
  EXPECT_EQ(dds_name(Topic::pose, "amr_a", true), "rt/amr_a/pose");
  EXPECT_EQ(dds_name(Topic::map, "", false), "rt/map");
  EXPECT_EQ(namespace_path("/amr_a/"), "amr_a");
  EXPECT_EQ(namespace_path("/"), "");
  EXPECT_TRUE(ros2_face_topic(Topic::ros_tf));
  EXPECT_FALSE(ros2_face_topic(Topic::plan));
  EXPECT_TRUE(per_robot(Topic::ros_odom));
  EXPECT_FALSE(per_robot(Topic::ros_map));
}

TEST(Participant, OneNameNeverCarriesTwoTypes) {
  config::CommConfig c;
  c.domain_id = 12;
  auto p = Participant::create(c, "two_types").value();
  using eprosima::fastdds::dds::TypeSupport;
  ASSERT_TRUE(p->topic("rt/amr/map", TypeSupport(new msg::Grid8PubSubType())).ok());
  EXPECT_TRUE(p->topic("rt/amr/map", TypeSupport(new msg::Grid8PubSubType())).ok());
  const auto clash =
      p->topic("rt/amr/map", TypeSupport(new nav_msgs::msg::dds_::OccupancyGrid_PubSubType()));
  ASSERT_FALSE(clash.ok()) << "a second type on one name would decode samples as the wrong one";
  EXPECT_NE(clash.error().message.find("already carries amr::msg::Grid8"), std::string::npos)
      << clash.error().message;
}

TEST(Qos, Ros2FaceUsesTheQosOfRos2Tools) {
  for (Topic t : {Topic::ros_map, Topic::ros_keepout_mask, Topic::ros_lane_mask,
                  Topic::ros_local_costmap, Topic::ros_global_costmap}) {
    const auto s = topic_qos(t);
    EXPECT_TRUE(s.reliable && s.transient_local && s.large) << ros_name(t, "r");
    EXPECT_EQ(s.depth, 1) << ros_name(t, "r");
  }
  EXPECT_TRUE(topic_qos(Topic::ros_amcl_pose).transient_local);
  EXPECT_TRUE(topic_qos(Topic::ros_regions).transient_local);
  EXPECT_FALSE(topic_qos(Topic::ros_scan).reliable) << "SensorDataQoS";
  EXPECT_EQ(topic_qos(Topic::ros_scan).depth, 5);
  EXPECT_EQ(topic_qos(Topic::ros_tf).depth, 100);
  EXPECT_FALSE(topic_qos(Topic::ros_tf).transient_local);
  EXPECT_TRUE(topic_qos(Topic::ros_tf_static).transient_local);
  EXPECT_EQ(writer_qos(Topic::ros_tf_static).history().depth, 1);
  EXPECT_EQ(reader_qos(Topic::ros_tf_static).history().depth, 100);
  EXPECT_TRUE(topic_qos(Topic::ros_goal_pose).reliable);
  EXPECT_FALSE(topic_qos(Topic::ros_goal_pose).transient_local);
}

TEST(Qos, FollowsTheDesignTable) {
  for (Topic t : {Topic::map, Topic::prohibition_mask, Topic::lane_mask, Topic::regions}) {
    const auto s = topic_qos(t);
    EXPECT_TRUE(s.reliable);
    EXPECT_TRUE(s.transient_local);
    EXPECT_EQ(s.depth, 1);
  }
  EXPECT_TRUE(topic_qos(Topic::region_state).transient_local);
  EXPECT_TRUE(topic_qos(Topic::ticket).reliable);
  EXPECT_TRUE(topic_qos(Topic::ticket_reply).reliable);
  EXPECT_FALSE(topic_qos(Topic::ticket).transient_local);
  EXPECT_EQ(topic_qos(Topic::pose).depth, 1);
  EXPECT_GT(topic_qos(Topic::pose).liveliness_lease.count(), 0);
  EXPECT_EQ(topic_qos(Topic::multi_robot).depth, 1);
  EXPECT_TRUE(topic_qos(Topic::own_ticket_reply).reliable) << "every reply counts";
  // Deltas (relay_radius_m) name only the robots that moved: the reader keeps several, the
  // server's best-effort writer (one per robot) one.
  EXPECT_GT(reader_qos(Topic::fleet).history().depth, 1);
  EXPECT_EQ(writer_qos(Topic::fleet).history().depth, 1);

  const auto w = writer_qos(Topic::map);
  EXPECT_EQ(w.durability().kind, eprosima::fastdds::dds::TRANSIENT_LOCAL_DURABILITY_QOS);
  EXPECT_EQ(w.reliability().kind, eprosima::fastdds::dds::RELIABLE_RELIABILITY_QOS);
  EXPECT_EQ(w.publish_mode().kind, eprosima::fastdds::dds::ASYNCHRONOUS_PUBLISH_MODE);
  const auto r = reader_qos(Topic::pose);
  EXPECT_EQ(r.liveliness().lease_duration.seconds, 1);
}

TEST(ParticipantQos, LocalProfileIsSharedMemoryAndLoopbackUnicastOnly) {
  config::CommConfig c;
  c.domain_id = 12;
  const auto q = participant_qos(c, "p");
  ASSERT_TRUE(q.ok()) << q.error().message;
  EXPECT_FALSE(q->transport().use_builtin_transports);
  ASSERT_EQ(q->transport().user_transports.size(), 2U);
  auto shm = std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(
      q->transport().user_transports[0]);
  ASSERT_TRUE(shm);
  EXPECT_GE(shm->segment_size(), 2000U * 2000U * 2U);
  auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
      q->transport().user_transports[1]);
  ASSERT_TRUE(udp);
  EXPECT_EQ(udp->interfaceWhiteList, std::vector<std::string>{"127.0.0.1"});
  const auto& b = q->wire_protocol().builtin;
  EXPECT_TRUE(b.metatrafficMulticastLocatorList.empty());
  ASSERT_EQ(b.initialPeersList.size(), 1U);
  ASSERT_EQ(b.metatrafficUnicastLocatorList.size(), 1U);
}

// A restarted process must not take its dead predecessor's shared-memory port
// (comm/src/shm_unicast.hpp), and a default-numbered participant cannot have ours.
TEST(ParticipantQos, EveryParticipantGetsASharedMemoryPortNoDefaultNumberedOneUses) {
  config::CommConfig c;
  c.domain_id = 12;
  const auto first = participant_qos(c, "p");
  const auto second = participant_qos(c, "q");
  c.transport = "network";
  c.interfaces = {"10.0.0.2"};
  const auto third = participant_qos(c, "r");
  ASSERT_TRUE(first.ok() && second.ok() && third.ok());
  std::vector<std::uint32_t> shm_ports;
  for (const auto* q : {&*first, &*second, &*third}) {
    const auto& user = q->wire_protocol().default_unicast_locator_list;
    ASSERT_EQ(user.size(), 2U);
    const auto& shm = *user.begin();
    const auto& udp = *(user.begin() + 1);
    EXPECT_EQ(shm.kind, LOCATOR_KIND_SHM);
    EXPECT_GT(shm.port, 65535U) << "a port a default-numbered participant could have had";
    EXPECT_EQ(shm.address[0], 'U') << "Fast DDS's spelling of a unicast shared-memory locator";
    shm_ports.push_back(shm.port);
    EXPECT_EQ(udp.kind, LOCATOR_KIND_UDPv4);
    EXPECT_EQ(udp.port, 0U) << "UDP keeps the well-known port of the participant id";
  }
  EXPECT_NE(shm_ports[0], shm_ports[1]);
  EXPECT_NE(shm_ports[1], shm_ports[2]);
  EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::toIPv4string(
                *(first->wire_protocol().default_unicast_locator_list.begin() + 1)),
            "127.0.0.1");
  EXPECT_EQ(eprosima::fastrtps::rtps::IPLocator::toIPv4string(
                *(third->wire_protocol().default_unicast_locator_list.begin() + 1)),
            "0.0.0.0")
      << "network: every whitelisted interface, as Fast DDS's default";
}

TEST(ParticipantQos, BadProfilesNameTheField) {
  config::CommConfig c;
  c.transport = "network";
  auto q = participant_qos(c, "p");
  ASSERT_FALSE(q.ok());
  EXPECT_NE(q.error().message.find("comm.interfaces"), std::string::npos);
  c.interfaces = {"10.0.0.2"};
  EXPECT_TRUE(participant_qos(c, "p").ok());
  c.transport = "carrier_pigeon";
  EXPECT_FALSE(participant_qos(c, "p").ok());
  c.transport = "local";
  c.discovery_server = "localhost";
  q = participant_qos(c, "p");
  ASSERT_FALSE(q.ok());
  EXPECT_NE(q.error().message.find("comm.discovery_server"), std::string::npos);
  c.discovery_server = "127.0.0.1:11811";
  q = participant_qos(c, "p");
  ASSERT_TRUE(q.ok());
  EXPECT_EQ(q->wire_protocol().builtin.discovery_config.m_DiscoveryServers.size(), 1U);
  c.domain_id = 300;
  EXPECT_FALSE(participant_qos(c, "p").ok());
}

}  // namespace
}  // namespace amr::comm
