// The operator side over real Fast DDS: what `amr sim --world-only` and `amr ctl` rely on to
// feed a robot daemon its scans and to watch its pose.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>
#include <vector>

#include "amr/comm/converters.hpp"
#include "amr/comm/dds_ports.hpp"
#include "amr/comm/participant.hpp"
#include "amr/comm/robot_ops.hpp"
#include "amr/comm/typed_pubsub.hpp"
#include "amr/msg/amr_msgsPubSubTypes.h"
#include "amr/msg/ros2_msgsPubSubTypes.h"
#include "port_harness.hpp"

namespace amr::comm {
namespace {

using namespace std::chrono_literals;

template <class Pred>
bool eventually(Pred pred, std::chrono::milliseconds timeout = 10s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (pred()) {
      return true;
    }
    std::this_thread::sleep_for(10ms);
  }
  return pred();
}

TEST(OperatorPort, WatchesARobotsPoseWithItsStampAndDropsImpostors) {
  config::CommConfig c;
  c.domain_id = testing::unique_domain_id();
  auto op = std::move(make_dds_operator_port(c, "op").value());
  std::mutex m;
  std::vector<RobotPoseSample> seen;
  ASSERT_TRUE(op->watch_pose("amr_a", [&](const RobotPoseSample& p) {
                  std::lock_guard l(m);
                  seen.push_back(p);
                }).ok());
  EXPECT_FALSE(op->watch_pose("bad id!", [](const RobotPoseSample&) {}).ok());

  // A raw writer on /amr_a/pose: a good pose, then one claiming to be amr_b, then a NaN.
  auto raw = Participant::create(c, "raw").value();
  auto w = std::move(
      Writer<msg::RobotPose, msg::RobotPosePubSubType>::create(raw, Topic::pose, "amr_a").value());
  ASSERT_TRUE(eventually([&] { return w->matched() > 0; }));
  const msg::RobotPose good =
      to_msg(RobotPoseSample{"amr_a", {1.5, -2.0, 0.25}, {0.3, 0.1}, 0.3, 123456789}).value();
  msg::RobotPose impostor = good;
  impostor.robot_id("amr_b");
  msg::RobotPose nan_pose = good;
  nan_pose.x_m(std::nan(""));
  ASSERT_TRUE(eventually([&] {
    w->write(good);
    std::lock_guard l(m);
    return !seen.empty();
  }));
  w->write(impostor);
  w->write(nan_pose);
  msg::RobotPose last = good;
  last.stamp_ns(987654321);
  ASSERT_TRUE(eventually([&] {
    w->write(last);
    std::lock_guard l(m);
    return seen.back().stamp_ns == 987654321;
  }));
  std::lock_guard l(m);
  for (const RobotPoseSample& p : seen) {
    EXPECT_EQ(p.robot_id, "amr_a");
    EXPECT_TRUE(std::isfinite(p.pose.x));
  }
  EXPECT_DOUBLE_EQ(seen.front().pose.x, 1.5);
  EXPECT_DOUBLE_EQ(seen.front().pose.yaw, 0.25);
  EXPECT_EQ(seen.front().stamp_ns, 123456789);
}

TEST(OperatorPort, ScansReachTheDaemonIntactAndBadOnesAreRefusedAtTheSender) {
  config::CommConfig c;
  c.domain_id = testing::unique_domain_id();
  std::mutex m;
  std::vector<ScanSample> scans;
  auto daemon = std::move(make_dds_daemon_port(c, "amr_a").value());
  DaemonHandlers h;
  h.on_scan = [&](const ScanSample& s) {
    std::lock_guard l(m);
    scans.push_back(s);
  };
  ASSERT_TRUE(daemon->start(std::move(h), true).ok());
  auto op = std::move(make_dds_operator_port(c, "op").value());

  ScanSample s;
  s.stamp_ns = 42;
  s.angle_min_rad = -3.0F;
  s.angle_increment_rad = 0.0175F;
  s.range_min_m = 0.05F;
  s.range_max_m = 12.0F;
  s.sensor_pose = {0.1, 0.0, 0.0};
  s.ranges_m = {1.0F, 2.5F, std::numeric_limits<float>::infinity(), 11.9F};
  ASSERT_TRUE(eventually([&] {
    EXPECT_TRUE(op->publish_scan("amr_a", s).ok());
    std::lock_guard l(m);
    return !scans.empty();
  }));
  {
    std::lock_guard l(m);
    EXPECT_EQ(scans.front().stamp_ns, 42);
    EXPECT_EQ(scans.front().ranges_m, s.ranges_m);
    EXPECT_DOUBLE_EQ(scans.front().sensor_pose.x, 0.1);
  }
  ScanSample bad = s;
  bad.range_max_m = 0.01F;  // below range_min
  const auto refused = op->publish_scan("amr_a", bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("range_max"), std::string::npos)
      << refused.error().message;
}

}  // namespace
}  // namespace amr::comm

namespace amr::comm {
namespace {

// /<robot>/plan is nav_msgs/Path on the wire (rviz2 reads it): the ROS 2 type name, header
// stamp as sec + nanosec, frame "map", yaw as a z-axis quaternion. An operator port reads it
// back as a PlanSample, and one that joins late still gets the newest (transient local).
TEST(OperatorPort, APlanIsANavMsgsPathThatALateReaderStillGets) {
  config::CommConfig c;
  c.domain_id = testing::unique_domain_id();
  auto daemon = std::move(make_dds_daemon_port(c, "amr_a").value());
  PlanSample plan;
  plan.robot_id = "amr_a";
  plan.stamp_ns = 1'766'000'000'123'456'789;
  plan.poses = {{1.0, 2.0, 0.0}, {1.5, 2.0, M_PI / 2}, {1.5, 3.0, -3.0}};
  ASSERT_TRUE(daemon->publish_plan(plan));
  PlanSample bad = plan;
  bad.poses[1].x = std::nan("");
  EXPECT_FALSE(daemon->publish_plan(bad));
  bad = plan;
  bad.robot_id = "amr_b";
  EXPECT_FALSE(daemon->publish_plan(bad)) << "a plan of another robot on amr_a's topic";

  EXPECT_EQ(nav_msgs::msg::dds_::Path_PubSubType().getName(),
            std::string("nav_msgs::msg::dds_::Path_"));
  auto raw = Participant::create(c, "raw").value();
  std::mutex m;
  std::vector<nav_msgs::msg::dds_::Path_> wire;
  auto reader =
      std::move(Reader<nav_msgs::msg::dds_::Path_, nav_msgs::msg::dds_::Path_PubSubType>::create(
                    raw, Topic::plan, "amr_a",
                    [&](nav_msgs::msg::dds_::Path_&& p, const SampleMeta&) {
                      std::lock_guard l(m);
                      wire.push_back(std::move(p));
                    })
                    .value());
  auto op = std::move(make_dds_operator_port(c, "op").value());
  std::vector<PlanSample> read;
  ASSERT_TRUE(op->watch_plan("amr_a", [&](const PlanSample& p) {
                  std::lock_guard l(m);
                  read.push_back(p);
                }).ok());
  ASSERT_TRUE(eventually([&] {
    std::lock_guard l(m);
    return !wire.empty() && !read.empty();
  }));
  std::lock_guard l(m);
  const auto& w = wire.front();
  EXPECT_EQ(w.header().stamp().sec(), 1'766'000'000);
  EXPECT_EQ(w.header().stamp().nanosec(), 123'456'789U);
  EXPECT_EQ(w.header().frame_id(), "map");
  ASSERT_EQ(w.poses().size(), 3U);
  EXPECT_EQ(w.poses()[1].header().frame_id(), "map");
  EXPECT_DOUBLE_EQ(w.poses()[1].pose().position().x(), 1.5);
  EXPECT_NEAR(w.poses()[1].pose().orientation().z(), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(w.poses()[1].pose().orientation().w(), std::sqrt(0.5), 1e-12);
  const PlanSample& back = read.front();
  EXPECT_EQ(back.robot_id, "amr_a");
  EXPECT_EQ(back.stamp_ns, plan.stamp_ns);
  ASSERT_EQ(back.poses.size(), 3U);
  EXPECT_NEAR(back.poses[1].yaw, M_PI / 2, 1e-12);
  EXPECT_NEAR(back.poses[2].yaw, -3.0, 1e-12);
}

}  // namespace
}  // namespace amr::comm

namespace amr::comm {
namespace {

// A status naming another robot on amr_a's topic is an impostor: the dashboard would draw it
// as that robot (and watch its topics). Dropped like an impostor pose.
TEST(OperatorPort, AStatusOfAnotherRobotOnARobotsTopicIsDropped) {
  config::CommConfig c;
  c.domain_id = testing::unique_domain_id();
  auto op = std::move(make_dds_operator_port(c, "op").value());
  std::mutex m;
  std::vector<std::string> seen;
  ASSERT_TRUE(op->watch_status("amr_a", [&](const RobotStatusSample& s) {
                  std::lock_guard l(m);
                  seen.push_back(s.robot_id + ":" + s.state);
                }).ok());
  auto raw = Participant::create(c, "raw").value();
  auto w = std::move(
      Writer<msg::RobotStatus, msg::RobotStatusPubSubType>::create(raw, Topic::status, "amr_a")
          .value());
  msg::RobotStatus impostor;
  impostor.robot_id("amr_b");
  impostor.state("idle");
  msg::RobotStatus own = impostor;
  own.robot_id("amr_a");
  own.state("driving");
  ASSERT_TRUE(eventually([&] {
    w->write(impostor);
    w->write(own);
    std::lock_guard l(m);
    return !seen.empty();
  }));
  std::lock_guard l(m);
  for (const auto& s : seen) {
    EXPECT_EQ(s, "amr_a:driving");
  }
}

}  // namespace
}  // namespace amr::comm
