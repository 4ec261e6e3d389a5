// The robot's ROS 2 face over real Fast DDS in one process: make_dds_daemon_port with
// comm.ros2 on, and a plain eProsima participant (no project code: what a ROS 2 node's rmw
// does) with the ROS 2 types and rclcpp's QoS, reading odom, /tf, amcl_pose and both costmaps
// and writing scan, goal_pose, initialpose and /tf_static.
//
// Domain ids 20..27: no other test uses them (port_harness.hpp takes 40..229, the integration
// tests 100..231).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>
#include <vector>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>

#include "amr/comm/robot_ops.hpp"
#include "amr/core/angles.hpp"
#include "amr/msg/ros2_msgsPubSubTypes.h"

namespace amr::comm {
namespace {

using namespace std::chrono_literals;
namespace dds = eprosima::fastdds::dds;

int face_domain_id() {
  static int counter = 0;
  return 20 + (static_cast<int>(::getpid()) * 3 + counter++) % 8;
}

template <class Pred>
bool eventually(Pred pred, std::chrono::milliseconds timeout = 15s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) {
      return true;
    }
    std::this_thread::sleep_for(10ms);
  }
  return pred();
}

/// A bare Fast DDS participant on 127.0.0.1 (UDP, unicast discovery: as the `local` profile).
class PlainRos2Node {
 public:
  explicit PlainRos2Node(int domain) {
    dds::DomainParticipantQos q = dds::PARTICIPANT_QOS_DEFAULT;
    q.name("plain_ros2_node");
    q.transport().use_builtin_transports = false;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    udp->maxInitialPeersRange = 32;
    q.transport().user_transports.push_back(udp);
    eprosima::fastrtps::rtps::Locator_t loopback;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(loopback, "127.0.0.1");
    loopback.port = 0;
    q.wire_protocol().builtin.initialPeersList.push_back(loopback);
    q.wire_protocol().builtin.metatrafficUnicastLocatorList.push_back(loopback);
    q.wire_protocol().default_unicast_locator_list.push_back(loopback);
    participant_ = dds::DomainParticipantFactory::get_instance()->create_participant(domain, q);
    publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  }
  ~PlainRos2Node() {
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  PlainRos2Node(const PlainRos2Node&) = delete;
  PlainRos2Node& operator=(const PlainRos2Node&) = delete;

  /// One topic per name (each test names a topic once).
  template <class PubSubT>
  dds::Topic* topic(const std::string& name) {
    dds::TypeSupport type(new PubSubT());
    (void)type.register_type(participant_);
    return participant_->create_topic(name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
  }
  /// rclcpp's QoS: reliable or best effort, volatile or transient local, keep last `depth`.
  template <class PubSubT>
  dds::DataReader* reader(const std::string& name, bool transient_local, int depth = 10) {
    dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
    q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    q.durability().kind =
        transient_local ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
    q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = depth;
    return subscriber_->create_datareader(topic<PubSubT>(name), q);
  }
  template <class PubSubT>
  dds::DataWriter* writer(const std::string& name, bool reliable, bool transient_local) {
    dds::DataWriterQos q = dds::DATAWRITER_QOS_DEFAULT;
    q.reliability().kind =
        reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
    q.durability().kind =
        transient_local ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
    q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = transient_local ? 1 : 10;
    return publisher_->create_datawriter(topic<PubSubT>(name), q);
  }

 private:
  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
};

int matched(dds::DataWriter* w) {
  dds::PublicationMatchedStatus s;
  w->get_publication_matched_status(s);
  return s.current_count;
}
int matched(dds::DataReader* r) {
  dds::SubscriptionMatchedStatus s;
  r->get_subscription_matched_status(s);
  return s.current_count;
}

/// The newest sample a reader holds, taking everything it has.
template <class MsgT>
bool take_newest(dds::DataReader* r, MsgT& out) {
  MsgT msg;
  dds::SampleInfo info;
  bool got = false;
  while (r->take_next_sample(&msg, &info) == ReturnCode_t::RETCODE_OK) {
    if (info.valid_data) {
      out = msg;
      got = true;
    }
  }
  return got;
}

/// What the port's handlers saw (listener threads).
struct Seen {
  std::mutex m;
  std::vector<GoalSample> goals;
  std::vector<std::pair<std::uint64_t, std::string>> bad_goals;
  std::vector<ScanSample> scans;
  std::vector<Rejection> rejected;
  std::vector<std::pair<core::Pose2, PlanarCovariance>> initial;

  DaemonHandlers handlers() {
    DaemonHandlers h;
    h.on_goal = [this](const GoalSample& g) {
      const std::lock_guard l(m);
      goals.push_back(g);
    };
    h.on_bad_goal = [this](std::uint64_t seq, const std::string& reason) {
      const std::lock_guard l(m);
      bad_goals.emplace_back(seq, reason);
    };
    h.on_scan = [this](const ScanSample& s) {
      const std::lock_guard l(m);
      scans.push_back(s);
    };
    h.on_rejected = [this](const Rejection& r) {
      const std::lock_guard l(m);
      rejected.push_back(r);
    };
    h.on_initial_pose = [this](const core::Pose2& p, const PlanarCovariance& c) {
      const std::lock_guard l(m);
      initial.emplace_back(p, c);
    };
    return h;
  }
  template <class F>
  auto with(F f) {
    const std::lock_guard l(m);
    return f();
  }
};

config::CommConfig face_config(bool enabled) {
  config::CommConfig c;
  c.domain_id = face_domain_id();
  c.ros2.enabled = enabled;
  c.ros2.scan_mount = {0.1, -0.05, 0.0};
  return c;
}

TEST(Ros2RobotFace, Ros2ToolsReadOdomTfAmclPoseAndBothCostmaps) {
  const config::CommConfig c = face_config(true);
  auto port = std::move(make_dds_daemon_port(c, "amr_a").value());
  Seen seen;
  ASSERT_TRUE(port->start(seen.handlers(), false).ok());
  EXPECT_TRUE(port->ros2_face());

  PlainRos2Node node(c.domain_id);
  auto* odom = node.reader<nav_msgs::msg::dds_::Odometry_PubSubType>("rt/amr_a/odom", false);
  auto* tf = node.reader<tf2_msgs::msg::dds_::TFMessage_PubSubType>("rt/tf", false, 100);
  auto* amcl = node.reader<geometry_msgs::msg::dds_::PoseWithCovarianceStamped_PubSubType>(
      "rt/amr_a/amcl_pose", true, 1);
  auto* local = node.reader<nav_msgs::msg::dds_::OccupancyGrid_PubSubType>(
      "rt/amr_a/local_costmap/costmap", true, 1);
  auto* global = node.reader<nav_msgs::msg::dds_::OccupancyGrid_PubSubType>(
      "rt/amr_a/global_costmap/costmap", true, 1);
  for (auto* r : {odom, tf, amcl, local, global}) {
    ASSERT_NE(r, nullptr);
  }
  ASSERT_TRUE(eventually([&] {
    return matched(odom) > 0 && matched(tf) > 0 && matched(amcl) > 0 && matched(local) > 0 &&
           matched(global) > 0;
  }));

  // Transient local: published before the costmap readers look again, still delivered.
  core::Grid<std::uint8_t> costs(core::GridGeometry{4, 2, 0.05, {-1.0, -0.5, 0.0}}, 0);
  costs.at({1, 0}) = 253;
  costs.at({2, 0}) = 254;
  costs.at({3, 0}) = 255;
  costs.at({0, 1}) = 100;
  ASSERT_TRUE(port->publish_ros_costmap(RosCostmap::local, costs, 2'000'000'000).ok());
  costs.at({0, 0}) = 254;
  ASSERT_TRUE(port->publish_ros_costmap(RosCostmap::global, costs, 2'000'000'000).ok());
  AmclPoseSample est;
  est.stamp_ns = 3'000'000'000;
  est.pose = {2.0, 1.0, 0.3};
  est.covariance = {0.04, 0.01, 0.002, 0.01, 0.09, 0.003, 0.002, 0.003, 0.05};
  ASSERT_TRUE(port->publish_ros_amcl_pose(est).ok());
  OdometryTfSample o;
  o.stamp_ns = 4'000'000'000;
  o.odom_pose = {1.0, 0.5, 0.2};
  o.twist = {0.3, 0.05};
  o.map_from_odom = {0.9, 0.4, 0.1};

  nav_msgs::msg::dds_::Odometry_ odom_msg;
  tf2_msgs::msg::dds_::TFMessage_ tf_msg;
  geometry_msgs::msg::dds_::PoseWithCovarianceStamped_ amcl_msg;
  nav_msgs::msg::dds_::OccupancyGrid_ local_msg;
  nav_msgs::msg::dds_::OccupancyGrid_ global_msg;
  bool got_odom = false;
  bool got_tf = false;
  bool got_amcl = false;
  bool got_local = false;
  bool got_global = false;
  ASSERT_TRUE(eventually([&] {
    (void)port->publish_ros_odometry(o);  // volatile: until a sample arrives
    got_odom = take_newest(odom, odom_msg) || got_odom;
    got_tf = take_newest(tf, tf_msg) || got_tf;
    got_amcl = take_newest(amcl, amcl_msg) || got_amcl;
    got_local = take_newest(local, local_msg) || got_local;
    got_global = take_newest(global, global_msg) || got_global;
    return got_odom && got_tf && got_amcl && got_local && got_global;
  }));

  EXPECT_EQ(odom_msg.header().frame_id(), "amr_a/odom");
  EXPECT_EQ(odom_msg.child_frame_id(), "amr_a/base_link");
  EXPECT_EQ(odom_msg.header().stamp().sec(), 4);
  EXPECT_DOUBLE_EQ(odom_msg.pose().pose().position().x(), 1.0);
  EXPECT_DOUBLE_EQ(odom_msg.twist().twist().linear().x(), 0.3);
  EXPECT_DOUBLE_EQ(odom_msg.twist().twist().angular().z(), 0.05);

  ASSERT_EQ(tf_msg.transforms().size(), 2U);
  EXPECT_EQ(tf_msg.transforms()[0].header().frame_id(), "map");
  EXPECT_EQ(tf_msg.transforms()[0].child_frame_id(), "amr_a/odom");
  EXPECT_DOUBLE_EQ(tf_msg.transforms()[0].transform().translation().x(), 0.9);
  EXPECT_EQ(tf_msg.transforms()[1].header().frame_id(), "amr_a/odom");
  EXPECT_EQ(tf_msg.transforms()[1].child_frame_id(), "amr_a/base_link");
  EXPECT_DOUBLE_EQ(tf_msg.transforms()[1].transform().translation().y(), 0.5);

  EXPECT_EQ(amcl_msg.header().frame_id(), "map");
  EXPECT_DOUBLE_EQ(amcl_msg.pose().pose().position().x(), 2.0);
  const auto& cov = amcl_msg.pose().covariance();
  EXPECT_EQ(cov[0], 0.04);
  EXPECT_EQ(cov[1], 0.01);
  EXPECT_EQ(cov[6], 0.01);
  EXPECT_EQ(cov[7], 0.09);
  EXPECT_EQ(cov[5], 0.002);
  EXPECT_EQ(cov[30], 0.002);
  EXPECT_EQ(cov[11], 0.003);
  EXPECT_EQ(cov[31], 0.003);
  EXPECT_EQ(cov[35], 0.05);
  EXPECT_EQ(cov[14], 0.0);

  EXPECT_EQ(local_msg.header().frame_id(), "map");
  EXPECT_EQ(local_msg.info().width(), 4U);
  EXPECT_EQ(local_msg.info().height(), 2U);
  EXPECT_FLOAT_EQ(local_msg.info().resolution(), 0.05F);
  EXPECT_DOUBLE_EQ(local_msg.info().origin().position().x(), -1.0);
  ASSERT_EQ(local_msg.data().size(), 8U);
  EXPECT_EQ(local_msg.data()[0], 0);
  EXPECT_EQ(local_msg.data()[1], 99);   // inscribed
  EXPECT_EQ(local_msg.data()[2], 100);  // lethal
  EXPECT_EQ(local_msg.data()[3], -1);   // unknown
  EXPECT_EQ(local_msg.data()[4], 1 + (97 * 99) / 251);
  ASSERT_EQ(global_msg.data().size(), 8U);
  EXPECT_EQ(global_msg.data()[0], 100);
}

TEST(Ros2RobotFace, Ros2ToolsDriveTheRobotScanGoalPoseInitialPoseAndTfStatic) {
  const config::CommConfig c = face_config(true);
  auto port = std::move(make_dds_daemon_port(c, "amr_a").value());
  Seen seen;
  ASSERT_TRUE(port->start(seen.handlers(), true).ok());

  PlainRos2Node node(c.domain_id);
  auto* statics =
      node.writer<tf2_msgs::msg::dds_::TFMessage_PubSubType>("rt/tf_static", true, true);
  auto* scan =
      node.writer<sensor_msgs::msg::dds_::LaserScan_PubSubType>("rt/amr_a/scan", false, false);
  auto* goal = node.writer<geometry_msgs::msg::dds_::PoseStamped_PubSubType>("rt/amr_a/goal_pose",
                                                                             true, false);
  auto* initial = node.writer<geometry_msgs::msg::dds_::PoseWithCovarianceStamped_PubSubType>(
      "rt/amr_a/initialpose", true, false);
  for (auto* w : {statics, scan, goal, initial}) {
    ASSERT_NE(w, nullptr);
  }
  ASSERT_TRUE(eventually([&] {
    return matched(statics) > 0 && matched(scan) > 0 && matched(goal) > 0 && matched(initial) > 0;
  }));

  // A scan in a frame /tf_static does not name: comm.ros2.scan_mount.
  sensor_msgs::msg::dds_::LaserScan_ s;
  s.header().frame_id("amr_a/laser");
  s.header().stamp().sec(9);
  s.angle_min(-1.0F);
  s.angle_max(1.0F);
  s.angle_increment(0.5F);
  s.range_min(0.1F);
  s.range_max(8.0F);
  s.ranges({1.0F, std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN(),
            2.0F, 3.0F});
  ASSERT_TRUE(eventually([&] {
    (void)scan->write(&s);  // best effort: until one arrives
    return seen.with([&] { return !seen.scans.empty(); });
  }));
  seen.with([&] {
    const ScanSample& got = seen.scans.front();
    EXPECT_EQ(got.stamp_ns, 9'000'000'000);
    EXPECT_FLOAT_EQ(got.angle_min_rad, -1.0F);
    EXPECT_FLOAT_EQ(got.angle_increment_rad, 0.5F);
    EXPECT_FLOAT_EQ(got.range_max_m, 8.0F);
    EXPECT_EQ(got.ranges_m.size(), 5U);
    EXPECT_TRUE(std::isinf(got.ranges_m[1]));
    EXPECT_TRUE(std::isnan(got.ranges_m[2]));
    EXPECT_DOUBLE_EQ(got.sensor_pose.x, 0.1);
    EXPECT_DOUBLE_EQ(got.sensor_pose.y, -0.05);
  });

  // /tf_static names it: base_link -> laser, 0.25 m ahead, turned by pi/2.
  tf2_msgs::msg::dds_::TFMessage_ st;
  st.transforms().resize(1);
  st.transforms()[0].header().frame_id("amr_a/base_link");
  st.transforms()[0].child_frame_id("amr_a/laser");
  st.transforms()[0].transform().translation().x(0.25);
  st.transforms()[0].transform().rotation().z(std::sin(core::kPi / 4.0));
  st.transforms()[0].transform().rotation().w(std::cos(core::kPi / 4.0));
  ASSERT_TRUE(statics->write(&st));
  ASSERT_TRUE(eventually([&] {
    (void)scan->write(&s);
    return seen.with([&] {
      return std::abs(seen.scans.back().sensor_pose.x - 0.25) < 1e-12 &&
             std::abs(seen.scans.back().sensor_pose.yaw - core::kPi / 2.0) < 1e-9;
    });
  }));

  // A broken scan: rejected with the reason, never on on_scan.
  s.range_max(0.0F);
  ASSERT_TRUE(eventually([&] {
    (void)scan->write(&s);
    return seen.with([&] { return !seen.rejected.empty(); });
  }));
  seen.with([&] {
    EXPECT_EQ(seen.rejected.front().topic, Topic::ros_scan);
    EXPECT_NE(seen.rejected.front().reason.find("range_max"), std::string::npos);
    for (const ScanSample& got : seen.scans) {  // good ones may still arrive, never a bad one
      EXPECT_FLOAT_EQ(got.range_max_m, 8.0F);
    }
  });

  // rviz2's "2D Goal Pose": map frame -> a goal with a port seq; another frame -> bad goal.
  geometry_msgs::msg::dds_::PoseStamped_ g;
  g.header().frame_id("map");
  g.pose().position().x(4.0);
  g.pose().position().y(1.0);
  g.pose().orientation().w(1.0);
  ASSERT_TRUE(goal->write(&g));
  g.header().frame_id("amr_a/odom");
  ASSERT_TRUE(goal->write(&g));
  g.header().frame_id("map");
  g.pose().position().x(std::numeric_limits<double>::quiet_NaN());
  ASSERT_TRUE(goal->write(&g));
  ASSERT_TRUE(eventually(
      [&] { return seen.with([&] { return seen.goals.size() + seen.bad_goals.size() == 3; }); }));
  seen.with([&] {
    ASSERT_EQ(seen.goals.size(), 1U);
    EXPECT_EQ(seen.goals[0].robot_id, "amr_a");
    EXPECT_EQ(seen.goals[0].seq, kRosGoalSeqBase + 1);
    EXPECT_DOUBLE_EQ(seen.goals[0].goal.x, 4.0);
    EXPECT_TRUE(check_goal(seen.goals[0]).ok());
    ASSERT_EQ(seen.bad_goals.size(), 2U);
    EXPECT_EQ(seen.bad_goals[0].first, kRosGoalSeqBase + 2);
    EXPECT_NE(seen.bad_goals[0].second.find("expected frame \"map\""), std::string::npos)
        << seen.bad_goals[0].second;
    EXPECT_EQ(seen.bad_goals[1].first, kRosGoalSeqBase + 3);
  });

  // rviz2's "2D Pose Estimate".
  geometry_msgs::msg::dds_::PoseWithCovarianceStamped_ ip;
  ip.header().frame_id("map");
  ip.pose().pose().position().x(5.0);
  ip.pose().pose().position().y(2.0);
  ip.pose().pose().orientation().z(std::sin(0.25));
  ip.pose().pose().orientation().w(std::cos(0.25));
  ip.pose().covariance()[0] = 0.25;
  ip.pose().covariance()[7] = 0.25;
  ip.pose().covariance()[35] = 0.0685;
  ASSERT_TRUE(initial->write(&ip));
  ip.header().frame_id("amr_a/odom");
  ASSERT_TRUE(initial->write(&ip));
  ip.header().frame_id("map");
  ip.pose().covariance()[35] = 0.0;
  ASSERT_TRUE(initial->write(&ip));
  ASSERT_TRUE(eventually([&] { return seen.with([&] { return seen.rejected.size() >= 3; }); }));
  seen.with([&] {
    ASSERT_EQ(seen.initial.size(), 1U);
    EXPECT_DOUBLE_EQ(seen.initial[0].first.x, 5.0);
    EXPECT_NEAR(seen.initial[0].first.yaw, 0.5, 1e-12);
    EXPECT_EQ(seen.initial[0].second[0], 0.25);
    EXPECT_EQ(seen.initial[0].second[4], 0.25);
    EXPECT_EQ(seen.initial[0].second[8], 0.0685);
    const Rejection& frame = seen.rejected[seen.rejected.size() - 2];
    const Rejection& variance = seen.rejected.back();
    EXPECT_EQ(frame.topic, Topic::ros_initialpose);
    EXPECT_NE(frame.reason.find("expected frame \"map\""), std::string::npos);
    EXPECT_NE(variance.reason.find("expected a variance in (0, "), std::string::npos);
  });
}

TEST(Ros2RobotFace, OffMeansNoRos2TopicAtAll) {
  const config::CommConfig c = face_config(false);
  auto port = std::move(make_dds_daemon_port(c, "amr_a").value());
  Seen seen;
  ASSERT_TRUE(port->start(seen.handlers(), true).ok());
  EXPECT_FALSE(port->ros2_face());
  PlainRos2Node node(c.domain_id);
  auto* odom = node.reader<nav_msgs::msg::dds_::Odometry_PubSubType>("rt/amr_a/odom", false);
  auto* goal = node.writer<geometry_msgs::msg::dds_::PoseStamped_PubSubType>("rt/amr_a/goal_pose",
                                                                             true, false);
  auto* statics =
      node.writer<tf2_msgs::msg::dds_::TFMessage_PubSubType>("rt/tf_static", true, true);
  // The port's own status writer is there (discovery works), the face's topics are not.
  auto* status_probe = node.reader<nav_msgs::msg::dds_::Path_PubSubType>("rt/amr_a/plan", true, 1);
  ASSERT_TRUE(eventually([&] { return matched(status_probe) > 0; }));
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(matched(odom), 0);
  EXPECT_EQ(matched(goal), 0);
  EXPECT_EQ(matched(statics), 0);
  EXPECT_TRUE(port->publish_ros_odometry({}).ok());  // nothing to do
}

}  // namespace
}  // namespace amr::comm
