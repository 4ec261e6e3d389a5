// The ROS 2 face of amrd as deployed: a ROS 2 tool (ROS 2 types, ROS 2 names, no bridge) sees
// /tf and odom and puts the robot somewhere else with an initialpose (rviz2's "2D Pose
// Estimate"). The whole ROS-only client is test/integration/ros2.
#include "amr/msg/ros2_msgsPubSubTypes.h"
#include "amrd_fixture.hpp"

namespace amr {
namespace {

template <class Pred>
bool wait_for(Pred pred, std::chrono::milliseconds timeout) {
  for (const auto until = std::chrono::steady_clock::now() + timeout;
       std::chrono::steady_clock::now() < until; std::this_thread::sleep_for(20ms)) {
    if (pred()) {
      return true;
    }
  }
  return pred();
}

/// The newest of what a ROS 2 reader got, counted.
template <class M>
struct Latest {
  std::mutex m;
  std::optional<M> msg;
  int count = 0;
  auto callback() {
    return [this](M&& got, const comm::SampleMeta&) {
      const std::lock_guard l(m);
      msg = std::move(got);
      ++count;
    };
  }
  std::optional<M> get() {
    const std::lock_guard l(m);
    return msg;
  }
};

double yaw(const geometry_msgs::msg::dds_::Quaternion_& q) {
  return std::atan2(2.0 * q.w() * q.z(), 1.0 - 2.0 * q.z() * q.z());
}

TEST_F(AmrdFixture, Ros2FacePublishesOdomAndTfAndTakesAnInitialPose) {
  // The site turns the face on everywhere (our own /map moves to /amr/map with it).
  dir_.write("traffic.yaml", "comm: {domain_id: " + std::to_string(domain_) +
                                 ", ros2: {enabled: true}}\nmap: room.yaml\n"
                                 "regions: regions.yaml\ncontrol_socket: ctl.sock\n");
  std::ofstream(dir_.path() / "robot.yaml", std::ios::app) << "comm: {ros2: {enabled: true}}\n";
  auto server = start_server();
  auto amrd = start_amrd();
  EXPECT_TRUE(has_line_containing(*amrd, "ROS 2 face on")) << joined(*amrd);
  config::CommConfig c;
  c.domain_id = domain_;
  auto p = std::move(comm::Participant::create(c, "ros2_tool").value());
  namespace gm = geometry_msgs::msg::dds_;
  Latest<nav_msgs::msg::dds_::Odometry_> odom;
  Latest<tf2_msgs::msg::dds_::TFMessage_> tf;
  Latest<gm::PoseWithCovarianceStamped_> amcl;
  auto odom_r =
      comm::Reader<nav_msgs::msg::dds_::Odometry_,
                   nav_msgs::msg::dds_::Odometry_PubSubType>::create(p, comm::Topic::ros_odom,
                                                                     "amr_a", odom.callback());
  auto tf_r =
      comm::Reader<tf2_msgs::msg::dds_::TFMessage_,
                   tf2_msgs::msg::dds_::TFMessage_PubSubType>::create(p, comm::Topic::ros_tf, "",
                                                                      tf.callback());
  auto amcl_r =
      comm::Reader<gm::PoseWithCovarianceStamped_,
                   gm::PoseWithCovarianceStamped_PubSubType>::create(p, comm::Topic::ros_amcl_pose,
                                                                     "amr_a", amcl.callback());
  ASSERT_TRUE(odom_r && tf_r && amcl_r);
  // /tf: map -> amr_a/odom -> amr_a/base_link, composing to the pose amrd holds.
  const auto tf_pose = [&]() -> std::optional<core::Pose2> {
    const auto m = tf.get();
    if (!m || m->transforms().size() != 2) {
      return std::nullopt;
    }
    const auto& a = m->transforms()[0].transform();
    const auto& b = m->transforms()[1].transform();
    return core::compose({a.translation().x(), a.translation().y(), yaw(a.rotation())},
                         {b.translation().x(), b.translation().y(), yaw(b.rotation())});
  };
  const auto near = [](const std::optional<core::Pose2>& q, double x, double y, double th) {
    return q && std::abs(q->x - x) < 0.05 && std::abs(q->y - y) < 0.05 &&
           std::abs(q->yaw - th) < 0.05;
  };
  ASSERT_TRUE(wait_for([&] { return near(tf_pose(), 1.0, 1.5, 0.0); }, 15s)) << joined(*amrd);
  const auto t = tf.get();
  EXPECT_EQ(t->transforms()[0].header().frame_id(), "map");
  EXPECT_EQ(t->transforms()[0].child_frame_id(), "amr_a/odom");
  EXPECT_EQ(t->transforms()[1].child_frame_id(), "amr_a/base_link");
  ASSERT_TRUE(wait_for([&] { return odom.get().has_value(); }, 5s));
  EXPECT_EQ(odom.get()->header().frame_id(), "amr_a/odom");
  EXPECT_EQ(odom.get()->child_frame_id(), "amr_a/base_link");
  EXPECT_GT(odom.get()->header().stamp().sec(), 1'700'000'000) << "wall-clock stamps";
  // tf_rate_hz 10 (the planning rate): about 20 in 2 s.
  const int before = [&] {
    const std::lock_guard l(tf.m);
    return tf.count;
  }();
  std::this_thread::sleep_for(2s);
  const int in_2s = [&] {
    const std::lock_guard l(tf.m);
    return tf.count;
  }() - before;
  EXPECT_GE(in_2s, 12);
  EXPECT_LE(in_2s, 24);

  // rviz2's "2D Pose Estimate": AMCL restarts there; amcl_pose and /tf follow.
  auto w = std::move(
      comm::Writer<gm::PoseWithCovarianceStamped_,
                   gm::PoseWithCovarianceStamped_PubSubType>::create(p,
                                                                     comm::Topic::ros_initialpose,
                                                                     "amr_a")
          .value());
  ASSERT_TRUE(wait_for([&] { return w->matched() > 0; }, 10s));
  gm::PoseWithCovarianceStamped_ ip;
  ip.header().frame_id("map");
  ip.pose().pose().position().x(3.0);
  ip.pose().pose().position().y(1.5);
  ip.pose().pose().orientation().z(std::sin(0.25));
  ip.pose().pose().orientation().w(std::cos(0.25));
  ip.pose().covariance()[0] = ip.pose().covariance()[7] = 0.01;
  ip.pose().covariance()[35] = 0.01;
  ASSERT_TRUE(w->write(ip));
  EXPECT_TRUE(amrd->wait_line("amrd: initialpose 1: AMCL re-initialised at (3.000, 1.500, 0.500)",
                              10s, true))
      << joined(*amrd);
  EXPECT_TRUE(wait_for(
      [&] {
        const auto a = amcl.get();
        return a &&
               near(core::Pose2{a->pose().pose().position().x(), a->pose().pose().position().y(),
                                yaw(a->pose().pose().orientation())},
                    3.0, 1.5, 0.5) &&
               a->pose().covariance()[35] == 0.01;
      },
      10s))
      << joined(*amrd);
  EXPECT_TRUE(wait_for([&] { return near(tf_pose(), 3.0, 1.5, 0.5); }, 5s));
  EXPECT_TRUE(robots_eventually("x=3.00", 5s)) << joined(*amrd);
  EXPECT_EQ(amrd->signal_and_wait(SIGINT, 20s), 0) << joined(*amrd);
}

// A robot with the face on and a server without it: the robot reads our map on /amr/map, where
// nobody writes, and says so when it gives up.
TEST_F(AmrdFixture, Ros2FaceOnlyOnTheRobotNamesTheServersMissingFace) {
  auto server = start_server();  // traffic.yaml without comm.ros2
  std::ofstream(dir_.path() / "robot.yaml", std::ios::app) << "comm: {ros2: {enabled: true}}\n";
  auto argv = amrd_argv();
  argv.insert(argv.end(), {"--map-timeout-s", "3"});
  ChildProcess amrd(argv, true);
  EXPECT_EQ(amrd.wait_exit(30s), 1 << 8) << joined(amrd);
  EXPECT_TRUE(has_line_containing(amrd, "the traffic server needs comm.ros2.enabled too"))
      << joined(amrd);
}

}  // namespace
}  // namespace amr
