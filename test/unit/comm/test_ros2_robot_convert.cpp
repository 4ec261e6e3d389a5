// The robot's ROS 2 face, message by message: the layouts rviz2 and tf2 read, and what the
// face refuses from ROS 2 senders (with the reason).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "amr/core/angles.hpp"
#include "ros2_robot_convert.hpp"
#include "ros2_wire.hpp"

namespace amr::comm::ros2 {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

TEST(Ros2RobotConvert, CovarianceGoesToTheRosSlotsOfXYAndYaw) {
  // xx, xy, xyaw / yx, yy, yyaw / yawx, yawy, yawyaw
  const PlanarCovariance c{1.0, 2.0, 3.0, 2.0, 4.0, 5.0, 3.0, 5.0, 6.0};
  const std::array<double, 36> r = covariance6(c);
  EXPECT_EQ(r[0], 1.0);   // xx
  EXPECT_EQ(r[1], 2.0);   // xy
  EXPECT_EQ(r[6], 2.0);   // yx
  EXPECT_EQ(r[7], 4.0);   // yy
  EXPECT_EQ(r[5], 3.0);   // x-yaw
  EXPECT_EQ(r[30], 3.0);  // yaw-x
  EXPECT_EQ(r[11], 5.0);  // y-yaw
  EXPECT_EQ(r[31], 5.0);  // yaw-y
  EXPECT_EQ(r[35], 6.0);  // yaw-yaw
  double others = 0.0;
  for (const std::size_t i : {2,  3,  4,  8,  9,  10, 12, 13, 14, 15, 16, 17, 18, 19,
                              20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 32, 33, 34}) {
    others += std::abs(r[i]);
  }
  EXPECT_EQ(others, 0.0);
  EXPECT_EQ(covariance3(r), c);
}

TEST(Ros2RobotConvert, AmclPoseInTheMapFrame) {
  AmclPoseSample s;
  s.stamp_ns = 12'000'000'345;
  s.pose = {1.0, -2.0, 0.5};
  s.covariance = {0.1, 0.0, 0.0, 0.0, 0.2, 0.0, 0.0, 0.0, 0.3};
  geometry_msgs::msg::dds_::PoseWithCovarianceStamped_ m;
  to_amcl_pose(s, "map", m);
  EXPECT_EQ(m.header().frame_id(), "map");
  EXPECT_EQ(m.header().stamp().sec(), 12);
  EXPECT_EQ(m.header().stamp().nanosec(), 345U);
  EXPECT_DOUBLE_EQ(m.pose().pose().position().x(), 1.0);
  EXPECT_NEAR(yaw_of(m.pose().pose().orientation()), 0.5, 1e-12);
  EXPECT_EQ(m.pose().covariance()[7], 0.2);
  EXPECT_EQ(m.pose().covariance()[35], 0.3);
}

TEST(Ros2RobotConvert, OdometryAndTfNameTheirFrames) {
  OdometryTfSample s;
  s.stamp_ns = 5'000'000'000;
  s.odom_pose = {3.0, 1.0, 0.25};
  s.twist = {0.4, -0.1};
  s.map_from_odom = {0.5, 0.2, -0.1};
  nav_msgs::msg::dds_::Odometry_ odom;
  to_odometry(s, "amr_a/odom", "amr_a/base_link", odom);
  EXPECT_EQ(odom.header().frame_id(), "amr_a/odom");
  EXPECT_EQ(odom.child_frame_id(), "amr_a/base_link");
  EXPECT_DOUBLE_EQ(odom.pose().pose().position().x(), 3.0);
  EXPECT_DOUBLE_EQ(odom.twist().twist().linear().x(), 0.4);
  EXPECT_DOUBLE_EQ(odom.twist().twist().angular().z(), -0.1);

  tf2_msgs::msg::dds_::TFMessage_ tf;
  to_tf(s, "map", "amr_a/odom", "amr_a/base_link", tf);
  ASSERT_EQ(tf.transforms().size(), 2U);
  const auto& a = tf.transforms()[0];
  const auto& b = tf.transforms()[1];
  EXPECT_EQ(a.header().frame_id(), "map");
  EXPECT_EQ(a.child_frame_id(), "amr_a/odom");
  EXPECT_EQ(b.header().frame_id(), "amr_a/odom");
  EXPECT_EQ(b.child_frame_id(), "amr_a/base_link");
  EXPECT_EQ(a.header().stamp().sec(), 5);
  // map -> odom composed with odom -> base is the base in the map.
  const core::Pose2 map_odom{a.transform().translation().x(), a.transform().translation().y(),
                             yaw_of(a.transform().rotation())};
  const core::Pose2 odom_base{b.transform().translation().x(), b.transform().translation().y(),
                              yaw_of(b.transform().rotation())};
  const core::Pose2 chained = core::compose(map_odom, odom_base);
  const core::Pose2 expected = core::compose(s.map_from_odom, s.odom_pose);
  EXPECT_NEAR(chained.x, expected.x, 1e-12);
  EXPECT_NEAR(chained.y, expected.y, 1e-12);
  EXPECT_NEAR(chained.yaw, expected.yaw, 1e-12);
  to_tf(s, "map", "amr_a/odom", "amr_a/base_link", tf);  // reused: still two
  EXPECT_EQ(tf.transforms().size(), 2U);
}

TEST(Ros2RobotConvert, CostsGoOutWithNav2sTranslation) {
  core::Grid<std::uint8_t> g(core::GridGeometry{5, 1, 0.05, {1.0, 2.0, 0.0}}, 0);
  const std::uint8_t in[5] = {0, 128, 253, 254, 255};
  for (int x = 0; x < 5; ++x) {
    g.at({x, 0}) = in[x];
  }
  nav_msgs::msg::dds_::OccupancyGrid_ m;
  to_occupancy_grid(g, nav2_cost_translation(), "map", 0, m);
  ASSERT_EQ(m.data().size(), 5U);
  EXPECT_EQ(m.data()[0], 0);
  EXPECT_EQ(m.data()[1], 1 + (97 * 127) / 251);
  EXPECT_EQ(m.data()[2], 99);
  EXPECT_EQ(m.data()[3], 100);
  EXPECT_EQ(m.data()[4], -1);
}

sensor_msgs::msg::dds_::LaserScan_ ros_scan(const std::string& frame) {
  sensor_msgs::msg::dds_::LaserScan_ m;
  m.header().frame_id(frame);
  m.header().stamp(ros_time(7'000'000'001));
  m.angle_min(-1.5F);
  m.angle_max(1.5F);
  m.angle_increment(1.0F);
  m.range_min(0.1F);
  m.range_max(10.0F);
  m.ranges({1.0F, std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
            2.5F});
  return m;
}

TEST(Ros2RobotConvert, ScanKeepsItsBeamsAndTakesTheMount) {
  auto s = scan_of(ros_scan("laser"), {0.2, 0.0, core::kPi});
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->stamp_ns, 7'000'000'001);
  EXPECT_FLOAT_EQ(s->angle_min_rad, -1.5F);
  EXPECT_FLOAT_EQ(s->angle_increment_rad, 1.0F);
  EXPECT_FLOAT_EQ(s->range_min_m, 0.1F);
  EXPECT_FLOAT_EQ(s->range_max_m, 10.0F);
  ASSERT_EQ(s->ranges_m.size(), 4U);
  EXPECT_TRUE(std::isnan(s->ranges_m[1]));
  EXPECT_TRUE(std::isinf(s->ranges_m[2]));
  EXPECT_DOUBLE_EQ(s->sensor_pose.x, 0.2);
  EXPECT_DOUBLE_EQ(s->sensor_pose.yaw, core::kPi);

  auto bad = ros_scan("laser");
  bad.range_max(0.05F);
  EXPECT_FALSE(scan_of(std::move(bad), {}).ok());
  auto empty = ros_scan("laser");
  empty.ranges().clear();
  EXPECT_FALSE(scan_of(std::move(empty), {}).ok());
  auto huge = ros_scan("laser");
  huge.ranges().resize(kMaxScanBeams + 1, 1.0F);
  const auto refused = scan_of(std::move(huge), {});
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("at most"), std::string::npos);
}

TEST(Ros2RobotConvert, StaticTransformsMountTheScanAlongAChain) {
  tf2_msgs::msg::dds_::TFMessage_ tf;
  tf.transforms().resize(2);
  tf.transforms()[0].header().frame_id("amr_a/base_link");
  tf.transforms()[0].child_frame_id("amr_a/mount");
  tf.transforms()[0].transform().translation().x(0.3);
  tf.transforms()[0].transform().rotation().w(1.0);
  tf.transforms()[1].header().frame_id("amr_a/mount");
  tf.transforms()[1].child_frame_id("amr_a/laser");
  tf.transforms()[1].transform().translation().y(0.1);
  tf.transforms()[1].transform().rotation().z(1.0);  // yaw pi
  tf.transforms()[1].transform().rotation().w(0.0);
  StaticTransforms st;
  st.add(tf);
  const auto one = st.pose_in("amr_a/base_link", "amr_a/mount");
  ASSERT_TRUE(one);
  EXPECT_DOUBLE_EQ(one->x, 0.3);
  const auto two = st.pose_in("amr_a/base_link", "/amr_a/laser");  // a leading '/' tolerated
  ASSERT_TRUE(two);
  EXPECT_NEAR(two->x, 0.3, 1e-12);
  EXPECT_NEAR(two->y, 0.1, 1e-12);
  EXPECT_NEAR(std::abs(two->yaw), core::kPi, 1e-12);
  EXPECT_FALSE(st.pose_in("amr_a/base_link", "amr_b/laser"));
  EXPECT_FALSE(st.pose_in("amr_b/base_link", "amr_a/laser"));
  const auto self = st.pose_in("amr_a/base_link", "amr_a/base_link");
  ASSERT_TRUE(self);
  EXPECT_EQ(self->x, 0.0);

  // A loop and a NaN never crash nor answer.
  tf2_msgs::msg::dds_::TFMessage_ loop;
  loop.transforms().resize(3);
  loop.transforms()[0].header().frame_id("a");
  loop.transforms()[0].child_frame_id("b");
  loop.transforms()[0].transform().rotation().w(1.0);
  loop.transforms()[1].header().frame_id("b");
  loop.transforms()[1].child_frame_id("a");
  loop.transforms()[1].transform().rotation().w(1.0);
  loop.transforms()[2].header().frame_id("amr_a/base_link");
  loop.transforms()[2].child_frame_id("nan_laser");
  loop.transforms()[2].transform().translation().x(kNan);
  loop.transforms()[2].transform().rotation().w(1.0);
  st.add(loop);
  EXPECT_FALSE(st.pose_in("amr_a/base_link", "a"));
  EXPECT_FALSE(st.pose_in("amr_a/base_link", "nan_laser"));
}

// A lidar under the deck (roll pi) sweeps the other way round: its scan is mirrored into the
// base frame, not silently taken as upright. Checked on one beam's end point in the base frame.
TEST(Ros2RobotConvert, AnUpsideDownLidarIsMirroredIntoTheBaseFrame) {
  tf2_msgs::msg::dds_::TFMessage_ tf;
  tf.transforms().resize(1);
  tf.transforms()[0].header().frame_id("amr_a/base_link");
  tf.transforms()[0].child_frame_id("amr_a/laser");
  tf.transforms()[0].transform().translation().x(0.2);
  tf.transforms()[0].transform().rotation().x(1.0);  // roll pi
  tf.transforms()[0].transform().rotation().w(0.0);
  StaticTransforms st;
  st.add(tf);
  const auto m = st.mount_in("amr_a/base_link", "amr_a/laser");
  ASSERT_TRUE(m);
  EXPECT_TRUE(m->mirrored);
  EXPECT_NEAR(m->pose.x, 0.2, 1e-12);
  EXPECT_NEAR(m->pose.yaw, 0.0, 1e-12);
  // Beam 0 of the lidar at +0.5 rad in its own frame (range 1) is at -0.5 rad in the base.
  sensor_msgs::msg::dds_::LaserScan_ in;
  in.angle_min(0.5F);
  in.angle_max(1.0F);
  in.angle_increment(0.25F);
  in.range_min(0.1F);
  in.range_max(10.0F);
  in.ranges({1.0F, 2.0F, 3.0F});
  const auto s = scan_of(std::move(in), m->pose, m->mirrored);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_FLOAT_EQ(s->angle_min_rad, -1.0F);
  EXPECT_FLOAT_EQ(s->angle_increment_rad, 0.25F);
  ASSERT_EQ(s->ranges_m.size(), 3U);
  EXPECT_FLOAT_EQ(s->ranges_m[2], 1.0F) << "beam 0 (range 1) now sweeps last, at -0.5 rad";
  EXPECT_FLOAT_EQ(s->ranges_m[0], 3.0F);
  // Upright mounts stay as they are.
  tf.transforms()[0].transform().rotation().x(0.0);
  tf.transforms()[0].transform().rotation().w(1.0);
  st.add(tf);
  const auto upright = st.mount_in("amr_a/base_link", "amr_a/laser");
  ASSERT_TRUE(upright);
  EXPECT_FALSE(upright->mirrored);
  // A frame id far longer than any name is not kept.
  tf.transforms()[0].child_frame_id(std::string(StaticTransforms::kMaxFrameIdLength + 1, 'x'));
  const std::size_t before = st.size();
  st.add(tf);
  EXPECT_EQ(st.size(), before);
}

geometry_msgs::msg::dds_::PoseStamped_ goal(const std::string& frame, double x) {
  geometry_msgs::msg::dds_::PoseStamped_ m;
  m.header().frame_id(frame);
  m.pose(ros_pose({x, 2.0, 0.7}));
  return m;
}

TEST(Ros2RobotConvert, GoalPoseOnlyInTheMapFrame) {
  const auto ok = goal_of(goal("map", 1.0), "map");
  ASSERT_TRUE(ok.ok());
  EXPECT_DOUBLE_EQ(ok->x, 1.0);
  EXPECT_NEAR(ok->yaw, 0.7, 1e-12);
  const auto odom = goal_of(goal("amr_a/odom", 1.0), "map");
  ASSERT_FALSE(odom.ok());
  EXPECT_NE(odom.error().message.find("expected frame \"map\""), std::string::npos)
      << odom.error().message;
  EXPECT_NE(odom.error().message.find("amr_a/odom"), std::string::npos);
  EXPECT_FALSE(goal_of(goal("map", kNan), "map").ok());
  auto zero = goal("map", 1.0);
  zero.pose().orientation().w(0.0);
  zero.pose().orientation().z(0.0);
  EXPECT_FALSE(goal_of(zero, "map").ok());
}

geometry_msgs::msg::dds_::PoseWithCovarianceStamped_ initial(const std::string& frame) {
  geometry_msgs::msg::dds_::PoseWithCovarianceStamped_ m;
  m.header().frame_id(frame);
  m.pose().pose(ros_pose({3.0, 4.0, -0.5}));
  std::array<double, 36> c{};
  c[0] = 0.25;  // rviz2's defaults
  c[7] = 0.25;
  c[35] = 0.06853891945200942;
  c[1] = 0.01;
  c[6] = 0.03;  // asymmetric: symmetrised
  m.pose().covariance(c);
  return m;
}

TEST(Ros2RobotConvert, InitialPoseChecksFrameNumbersAndVariances) {
  const auto ok = initial_pose_of(initial("map"), "map");
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  EXPECT_DOUBLE_EQ(ok->pose.x, 3.0);
  EXPECT_NEAR(ok->pose.yaw, -0.5, 1e-12);
  EXPECT_DOUBLE_EQ(ok->covariance[0], 0.25);
  EXPECT_DOUBLE_EQ(ok->covariance[4], 0.25);
  EXPECT_DOUBLE_EQ(ok->covariance[8], 0.06853891945200942);
  EXPECT_DOUBLE_EQ(ok->covariance[1], 0.02);
  EXPECT_DOUBLE_EQ(ok->covariance[3], 0.02);

  const auto frame = initial_pose_of(initial("odom"), "map");
  ASSERT_FALSE(frame.ok());
  EXPECT_NE(frame.error().message.find("expected frame \"map\""), std::string::npos);
  auto nan_pose = initial("map");
  nan_pose.pose().pose().position().y(kNan);
  EXPECT_FALSE(initial_pose_of(nan_pose, "map").ok());
  auto nan_cov = initial("map");
  nan_cov.pose().covariance()[5] = kNan;
  EXPECT_FALSE(initial_pose_of(nan_cov, "map").ok());
  auto zero = initial("map");
  zero.pose().covariance()[35] = 0.0;
  const auto refused = initial_pose_of(zero, "map");
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("yaw-yaw [35]"), std::string::npos);
  auto negative = initial("map");
  negative.pose().covariance()[7] = -1.0;
  EXPECT_FALSE(initial_pose_of(negative, "map").ok());
  auto indefinite = initial("map");
  indefinite.pose().covariance()[1] = 1.0;
  indefinite.pose().covariance()[6] = 1.0;
  EXPECT_FALSE(initial_pose_of(indefinite, "map").ok());
  // Huge variances are finite but would scatter AMCL's particles off the site.
  auto huge = initial("map");
  huge.pose().covariance()[0] = 1e200;
  const auto too_wide = initial_pose_of(huge, "map");
  ASSERT_FALSE(too_wide.ok());
  EXPECT_NE(too_wide.error().message.find("xx [0]: expected a variance in (0, "), std::string::npos)
      << too_wide.error().message;
  auto wide_yaw = initial("map");
  wide_yaw.pose().covariance()[35] = 100.0;
  EXPECT_FALSE(initial_pose_of(wide_yaw, "map").ok());
}

// The quaternion convention against literal numbers, not against our own inverse: yaw about
// +z is (0, 0, sin(yaw / 2), cos(yaw / 2)), and a quaternion of any length means its direction.
TEST(Ros2RobotConvert, QuaternionsAreRos2sForLiteralValues) {
  const auto p = ros_pose({1.0, 2.0, 0.25});
  EXPECT_DOUBLE_EQ(p.orientation().x(), 0.0);
  EXPECT_DOUBLE_EQ(p.orientation().y(), 0.0);
  EXPECT_DOUBLE_EQ(p.orientation().z(), std::sin(0.125));
  EXPECT_DOUBLE_EQ(p.orientation().w(), std::cos(0.125));
  geometry_msgs::msg::dds_::Quaternion_ q;
  q.z(1.0);
  q.w(1.0);  // |q| = sqrt(2): `ros2 topic pub` users write this for 90 degrees
  EXPECT_NEAR(yaw_of(q), M_PI / 2.0, 1e-12);
  q.z(-3.0);
  q.w(0.0);
  EXPECT_NEAR(std::abs(yaw_of(q)), M_PI, 1e-12);
  auto goal = geometry_msgs::msg::dds_::PoseStamped_();
  goal.header().frame_id("map");
  goal.pose().orientation().z(2.0);
  goal.pose().orientation().w(2.0);
  const auto g = goal_of(goal, "map");
  ASSERT_TRUE(g.ok());
  EXPECT_NEAR(g->yaw, M_PI / 2.0, 1e-12);
}

}  // namespace
}  // namespace amr::comm::ros2
