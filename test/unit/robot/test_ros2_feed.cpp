// The robot's side of the ROS 2 face (Ros2Feed and RobotNode's estimate / initial pose
// hand-over), against a recording DaemonPort: what goes out when, and an initial pose taken
// on the localization thread only.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>
#include <vector>

#include "amr/localization/ray_caster.hpp"
#include "amr/robot/ros2_feed.hpp"
#include "amr/test_support/alloc_counter.hpp"
#include "node_rig.hpp"

namespace amr::robot {
namespace {

using namespace std::chrono_literals;
using testing::NodeRig;

/// Records what the feed hands the port.
class RecordingPort final : public comm::DaemonPort {
 public:
  core::Status start(comm::DaemonHandlers /*handlers*/, bool /*with_scans*/) override { return {}; }
  core::Status publish_status(const comm::RobotStatusSample& /*status*/) override { return {}; }
  core::Status publish_plan(const comm::PlanSample& /*plan*/) override { return {}; }
  bool ros2_face() const noexcept override { return true; }
  core::Status publish_ros_amcl_pose(const comm::AmclPoseSample& e) override {
    amcl.push_back(e);
    return {};
  }
  core::Status publish_ros_odometry(const comm::OdometryTfSample& o) override {
    odometry.push_back(o);
    return {};
  }
  core::Status publish_ros_costmap(comm::RosCostmap which, const core::Grid<std::uint8_t>& costs,
                                   std::int64_t stamp_ns) override {
    (which == comm::RosCostmap::local ? local : global).push_back({costs.size(), stamp_ns});
    return {};
  }
  struct GridOut {
    std::size_t cells;
    std::int64_t stamp_ns;
  };
  std::vector<comm::AmclPoseSample> amcl;
  std::vector<comm::OdometryTfSample> odometry;
  std::vector<GridOut> local;
  std::vector<GridOut> global;
};

localization::LaserScan room_scan(const comm::Grid8Sample& map, const core::Pose2& pose) {
  localization::LaserScan scan;
  scan.angle_min = -core::kPi;
  scan.angle_increment = core::kTwoPi / 360.0;
  scan.range_min = 0.05;
  scan.range_max = 12.0;
  localization::cast_scan(map.grid, pose, 360, scan);
  return scan;
}

config::Ros2Config face(double tf_hz, double costmap_hz) {
  config::Ros2Config c;
  c.enabled = true;
  c.tf_rate_hz = tf_hz;
  c.costmap_rate_hz = costmap_hz;
  return c;
}

TEST(Ros2Feed, AmclPoseCarriesAmclsFullCovarianceOncePerEstimate) {
  NodeRig rig;
  RobotNode node(rig.options(), *rig.driver, *rig.port, rig.inbox, rig.map);
  RecordingPort port;
  Ros2Feed feed(face(10.0, 0.0));
  const core::Nanoseconds t0{10'000'000'000};
  (void)feed.publish(node, port, t0);
  ASSERT_EQ(port.amcl.size(), 1U);  // the start pose, so a late rviz2 sees the robot at once
  EXPECT_DOUBLE_EQ(port.amcl[0].pose.x, 1.0);
  EXPECT_EQ(port.amcl[0].stamp_ns, t0.count());        // no update time yet: when it went out
  EXPECT_DOUBLE_EQ(port.amcl[0].covariance[0], 0.01);  // initial_sigma_xy_m 0.1 squared

  node.on_scan(room_scan(rig.map, {1.0, 2.0, 0.0}), t0 + 50ms);
  (void)feed.publish(node, port, t0 + 100ms);
  (void)feed.publish(node, port, t0 + 200ms);  // no new estimate: nothing more
  ASSERT_EQ(port.amcl.size(), 2U);
  const LocalizationEstimate e = node.estimate();
  const comm::AmclPoseSample& out = port.amcl[1];
  EXPECT_EQ(out.stamp_ns, (t0 + 50ms).count());  // the update's time, not the publish's
  EXPECT_NEAR(out.pose.x, 1.0, 0.1);
  for (std::size_t i = 0; i < 9; ++i) {
    EXPECT_DOUBLE_EQ(out.covariance[i], e.covariance[i]) << i;
  }
  // A real filter's covariance: positive variances, symmetric, off-diagonals carried.
  EXPECT_GT(out.covariance[0], 0.0);
  EXPECT_GT(out.covariance[4], 0.0);
  EXPECT_GT(out.covariance[8], 0.0);
  EXPECT_DOUBLE_EQ(out.covariance[1], out.covariance[3]);
  EXPECT_DOUBLE_EQ(out.covariance[2], out.covariance[6]);
  EXPECT_DOUBLE_EQ(out.covariance[5], out.covariance[7]);
  EXPECT_NE(out.covariance[1], 0.0);
}

TEST(Ros2Feed, TfChainComposesToTheLocalizedPoseAndOdomIsInTheOdomFrame) {
  NodeRig rig;
  RobotNode node(rig.options(), *rig.driver, *rig.port, rig.inbox, rig.map);
  RecordingPort port;
  Ros2Feed feed(face(10.0, 0.0));
  const core::Nanoseconds t0{10'000'000'000};
  // A scan from slightly off the start: AMCL moves the map -> odom transform.
  node.on_scan(room_scan(rig.map, {1.05, 2.02, 0.02}), t0);
  (void)feed.publish(node, port, t0 + 10ms);
  ASSERT_EQ(port.odometry.size(), 1U);
  const comm::OdometryTfSample& o = port.odometry[0];
  EXPECT_EQ(o.stamp_ns, (t0 + 10ms).count());
  const core::Pose2 odom = node.control_outputs().odometry.pose;
  EXPECT_DOUBLE_EQ(o.odom_pose.x, odom.x);  // the wheel odometry, not the map pose
  EXPECT_DOUBLE_EQ(o.odom_pose.yaw, odom.yaw);
  const core::Pose2 chained = core::compose(o.map_from_odom, o.odom_pose);
  const core::Pose2 localized = node.pose();
  EXPECT_NEAR(chained.x, localized.x, 1e-12);
  EXPECT_NEAR(chained.y, localized.y, 1e-12);
  EXPECT_NEAR(chained.yaw, localized.yaw, 1e-12);
  EXPECT_NEAR(chained.x, node.estimate().pose.x, 1e-9);  // odometry did not move since
}

TEST(Ros2Feed, OdomAndTfKeepTheirRateWhetherThePlanningThreadIsFasterOrJitters) {
  NodeRig rig;
  RobotNode node(rig.options(), *rig.driver, *rig.port, rig.inbox, rig.map);
  const core::Nanoseconds t0{10'000'000'000};
  {
    RecordingPort port;
    Ros2Feed feed(face(10.0, 0.0));
    for (int i = 0; i < 100; ++i) {  // a 100 Hz caller for 1 s
      (void)feed.publish(node, port, t0 + i * 10ms);
    }
    EXPECT_EQ(port.odometry.size(), 10U);
  }
  {
    // The planning thread at 10 Hz waking 0..3 ms late by turns: still 10 Hz, not 5.
    RecordingPort port;
    Ros2Feed feed(face(10.0, 0.0));
    for (int i = 0; i < 20; ++i) {
      (void)feed.publish(node, port, t0 + i * 100ms + ((i % 2) == 0 ? 3ms : 0ms));
    }
    EXPECT_EQ(port.odometry.size(), 20U);
  }
  {
    // Slower than tf_rate_hz: one per call (the planning rate is the effective rate).
    RecordingPort port;
    Ros2Feed feed(face(50.0, 0.0));
    for (int i = 0; i < 10; ++i) {
      (void)feed.publish(node, port, t0 + i * 100ms);
    }
    EXPECT_EQ(port.odometry.size(), 10U);
  }
  {
    RecordingPort port;
    Ros2Feed feed(face(0.0, 0.0));  // 0: never
    for (int i = 0; i < 10; ++i) {
      (void)feed.publish(node, port, t0 + i * 100ms);
    }
    EXPECT_TRUE(port.odometry.empty());
  }
}

TEST(Ros2Feed, CostmapsGoOutOnlyWhenChangedAndAtMostAtTheirRate) {
  NodeRig rig;
  RobotNode node(rig.options(), *rig.driver, *rig.port, rig.inbox, rig.map);
  RecordingPort port;
  Ros2Feed feed(face(10.0, 1.0));
  const core::Nanoseconds t0{10'000'000'000};
  (void)feed.publish(node, port, t0);
  EXPECT_TRUE(port.local.empty());  // nothing composed yet: version 0 is not a costmap
  node.compose(t0);
  for (int i = 0; i < 30; ++i) {  // 3 s at 10 Hz without a change: one each
    (void)feed.publish(node, port, t0 + i * 100ms);
  }
  ASSERT_EQ(port.local.size(), 1U);
  ASSERT_EQ(port.global.size(), 1U);
  EXPECT_EQ(port.local[0].cells, node.local_costmap().acquire()->costs().size());
  EXPECT_EQ(port.global[0].cells, node.global_costmap().acquire()->costs().size());

  // Changing every cycle: at most 1 Hz.
  const core::Nanoseconds t1 = t0 + 3s;
  for (int i = 0; i < 30; ++i) {
    node.local_costmap().invalidate_master();
    node.global_costmap().invalidate_master();
    node.compose(t1 + i * 100ms);
    (void)feed.publish(node, port, t1 + i * 100ms);
  }
  EXPECT_EQ(port.local.size(), 1U + 3U);
  EXPECT_EQ(port.global.size(), 1U + 3U);
  for (std::size_t i = 1; i < port.local.size(); ++i) {
    EXPECT_GE(port.local[i].stamp_ns - port.local[i - 1].stamp_ns, 1'000'000'000);
  }

  RecordingPort never;
  Ros2Feed off(face(10.0, 0.0));
  (void)off.publish(node, never, t1 + 4s);
  EXPECT_TRUE(never.local.empty());
  EXPECT_TRUE(never.global.empty());
}

TEST(Ros2Feed, InitialPoseIsTakenOnTheLocalizationThreadWithoutAllocating) {
  NodeRig rig;
  RobotNode node(rig.options(), *rig.driver, *rig.port, rig.inbox, rig.map);
  RecordingPort port;
  Ros2Feed feed(face(10.0, 0.0));
  const core::Nanoseconds t0{10'000'000'000};
  (void)feed.publish(node, port, t0);
  const std::uint64_t before = node.estimate().updates;

  const core::Pose2 target{6.0, 1.5, 1.0};
  const std::array<double, 9> cov{0.04, 0.001, 0.0, 0.001, 0.09, 0.0, 0.0, 0.0, 0.02};
  std::uint64_t seq = 0;
  std::thread listener([&] { seq = node.request_initial_pose(target, cov); });
  listener.join();
  EXPECT_EQ(seq, 1U);
  // Not applied by the request itself: the localization thread takes it.
  EXPECT_EQ(node.estimate().updates, before);
  EXPECT_NEAR(node.pose().x, 1.0, 1e-9);

  std::uint64_t allocations = 1;
  node.on_no_scan(t0 + 20ms);  // warm-up of the costmap ports (a first pose)
  std::thread localization([&] {
    const test_support::AllocationCounter counter;
    node.on_no_scan(t0 + 100ms);
    allocations = counter.count();
  });
  localization.join();
  EXPECT_EQ(allocations, 0U);
  const LocalizationEstimate e = node.estimate();
  EXPECT_EQ(e.initial_pose_seq, 1U);
  EXPECT_TRUE(e.initial_pose_ok);
  EXPECT_EQ(e.updates, before + 1);
  EXPECT_NEAR(node.pose().x, 6.0, 1e-9);
  EXPECT_NEAR(node.pose().y, 1.5, 1e-9);
  EXPECT_NEAR(node.pose().yaw, 1.0, 1e-9);

  // The next amcl_pose says so, and the outcome is reported once.
  (void)feed.publish(node, port, t0 + 200ms);
  ASSERT_EQ(port.amcl.size(), 2U);
  EXPECT_DOUBLE_EQ(port.amcl[1].pose.x, 6.0);
  EXPECT_DOUBLE_EQ(port.amcl[1].covariance[4], 0.09);
  const auto outcome = feed.initial_pose_outcome(node);
  ASSERT_TRUE(outcome);
  EXPECT_TRUE(outcome->accepted);
  EXPECT_FALSE(feed.initial_pose_outcome(node));

  // AMCL's particles are around it: a scan from there keeps the robot there.
  node.on_scan(room_scan(rig.map, target), t0 + 300ms);
  EXPECT_NEAR(node.estimate().pose.x, 6.0, 0.15);
  EXPECT_NEAR(node.estimate().pose.y, 1.5, 0.15);
}

TEST(Ros2Feed, AnInitialPoseAmclRefusesLeavesTheEstimateAndSaysSo) {
  NodeRig rig;
  RobotNode node(rig.options(), *rig.driver, *rig.port, rig.inbox, rig.map);
  const LocalizationEstimate before = node.estimate();
  // Not positive semi-definite (the port checks this on arrival; AMCL is the last guard).
  (void)node.request_initial_pose({6.0, 1.5, 0.0},
                                  {0.01, 1.0, 0.0, 1.0, 0.01, 0.0, 0.0, 0.0, 0.01});
  node.on_no_scan(core::Nanoseconds{1'000'000'000});
  const LocalizationEstimate after = node.estimate();
  EXPECT_EQ(after.initial_pose_seq, 1U);
  EXPECT_FALSE(after.initial_pose_ok);
  EXPECT_EQ(after.updates, before.updates);
  EXPECT_NEAR(node.pose().x, 1.0, 1e-9);
}

}  // namespace
}  // namespace amr::robot
