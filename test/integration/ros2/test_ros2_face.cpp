// The ROS 2 face (issue 18) checked from outside, the way ROS 2 tools meet it: a witness
// participant made from config/ros2/fastdds_local.xml, with ROS 2 types compiled from this
// folder's own IDL (written from the public .msg files), talks to a real amr-traffic-server
// and a real amrd (--can virtual, --lidar topic) with `comm.ros2.enabled`. The witness is
// rviz2, a lidar driver and rviz2's goal tools at once: it reads the map, the masks, the
// regions, the costmaps, /tf, odom and amcl_pose, ray-casts the robot's LaserScans itself over
// the received map from the robot's true pose, sets the pose and sends a goal through the
// gate. docs/ros2.md's topic table is compared with what the two processes announce in DDS
// discovery. As root the test re-runs itself in a private network namespace. Domains 13-19 (the
// faces' own tests take 20-27 and 30-39).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include "amr/test_support/netns.hpp"
#include "amr/test_support/run_command.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "child_process.hpp"
#include "geometry_msgs/msg/PoseStampedPubSubTypes.h"
#include "geometry_msgs/msg/PoseWithCovarianceStampedPubSubTypes.h"
#include "nav2_msgs/msg/CostmapFilterInfoPubSubTypes.h"
#include "nav_msgs/msg/OccupancyGridPubSubTypes.h"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "nav_msgs/msg/PathPubSubTypes.h"
#include "ros2_site.hpp"
#include "ros2_witness.hpp"
#include "sensor_msgs/msg/LaserScanPubSubTypes.h"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"
#include "visualization_msgs/msg/MarkerArrayPubSubTypes.h"

namespace amr {
namespace {

using namespace std::chrono_literals;
using ros2_site::joined;
using test::ChildProcess;
namespace w = ros2_witness;

using OccupancyGrid = nav_msgs::msg::dds_::OccupancyGrid_;
using OccupancyGridType = nav_msgs::msg::dds_::OccupancyGrid_PubSubType;
using FilterInfo = nav2_msgs::msg::dds_::CostmapFilterInfo_;
using FilterInfoType = nav2_msgs::msg::dds_::CostmapFilterInfo_PubSubType;
using MarkerArray = visualization_msgs::msg::dds_::MarkerArray_;
using MarkerArrayType = visualization_msgs::msg::dds_::MarkerArray_PubSubType;
using PoseCov = geometry_msgs::msg::dds_::PoseWithCovarianceStamped_;
using PoseCovType = geometry_msgs::msg::dds_::PoseWithCovarianceStamped_PubSubType;
using PoseStamped = geometry_msgs::msg::dds_::PoseStamped_;
using PoseStampedType = geometry_msgs::msg::dds_::PoseStamped_PubSubType;
using Odometry = nav_msgs::msg::dds_::Odometry_;
using OdometryType = nav_msgs::msg::dds_::Odometry_PubSubType;
using Path = nav_msgs::msg::dds_::Path_;
using PathType = nav_msgs::msg::dds_::Path_PubSubType;
using TFMessage = tf2_msgs::msg::dds_::TFMessage_;
using TFMessageType = tf2_msgs::msg::dds_::TFMessage_PubSubType;
using LaserScan = sensor_msgs::msg::dds_::LaserScan_;
using LaserScanType = sensor_msgs::msg::dds_::LaserScan_PubSubType;

constexpr int kMarkerLineStrip = 4;
constexpr int kMarkerTextViewFacing = 9;
constexpr int kMarkerDeleteAll = 3;

std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::filesystem::path profile_file(const char* name) {
  return test_support::source_dir() / "config" / "ros2" / name;
}

double now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

double stamp_s(const builtin_interfaces::msg::dds_::Time_& t) {
  return static_cast<double>(t.sec()) + static_cast<double>(t.nanosec()) * 1e-9;
}

void set_now(builtin_interfaces::msg::dds_::Time_& t) {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::system_clock::now().time_since_epoch())
                      .count();
  t.sec(static_cast<std::int32_t>(ns / 1'000'000'000));
  t.nanosec(static_cast<std::uint32_t>(ns % 1'000'000'000));
}

double yaw_of(const geometry_msgs::msg::dds_::Quaternion_& q) {
  return std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()),
                    1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

void set_yaw(geometry_msgs::msg::dds_::Quaternion_& q, double yaw) {
  q.x(0.0);
  q.y(0.0);
  q.z(std::sin(yaw / 2.0));
  q.w(std::cos(yaw / 2.0));
}

struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double yaw = 0.0;
};

Pose2 compose(const Pose2& a, const Pose2& b) {
  return {a.x + std::cos(a.yaw) * b.x - std::sin(a.yaw) * b.y,
          a.y + std::sin(a.yaw) * b.x + std::cos(a.yaw) * b.y, a.yaw + b.yaw};
}

Pose2 inverse(const Pose2& a) {
  return {-std::cos(a.yaw) * a.x - std::sin(a.yaw) * a.y,
          std::sin(a.yaw) * a.x - std::cos(a.yaw) * a.y, -a.yaw};
}

Pose2 pose_of(const geometry_msgs::msg::dds_::Pose_& p) {
  return {p.position().x(), p.position().y(), yaw_of(p.orientation())};
}

double distance(const Pose2& a, double x, double y) {
  return std::hypot(a.x - x, a.y - y);
}

w::Grid grid_of(const OccupancyGrid& g) {
  w::Grid out;
  out.resolution = g.info().resolution();
  out.origin_x = g.info().origin().position().x();
  out.origin_y = g.info().origin().position().y();
  out.width = static_cast<int>(g.info().width());
  out.height = static_cast<int>(g.info().height());
  out.data.assign(g.data().begin(), g.data().end());
  return out;
}

/// The cell value of `g` at world (x, y); 127 (no such value in an OccupancyGrid) outside.
int cell_at(const OccupancyGrid& g, double x, double y) {
  const double res = g.info().resolution();
  const auto cx = static_cast<long>(std::floor((x - g.info().origin().position().x()) / res));
  const auto cy = static_cast<long>(std::floor((y - g.info().origin().position().y()) / res));
  if (cx < 0 || cy < 0 || cx >= static_cast<long>(g.info().width()) ||
      cy >= static_cast<long>(g.info().height())) {
    return 127;
  }
  return g.data()[static_cast<std::size_t>(cy) * g.info().width() + static_cast<std::size_t>(cx)];
}

// --- no processes: the shipped files -------------------------------------------------------

TEST(Ros2Profiles, LocalProfileMakesAParticipantAndNetworkTemplateParses) {
  std::string error;
  auto witness = w::Witness::create(profile_file("fastdds_local.xml").string(), "amr_local",
                                    13 + ::getpid() % 7, error);
  ASSERT_NE(witness, nullptr) << error;
  auto* factory = eprosima::fastdds::dds::DomainParticipantFactory::get_instance();
  ASSERT_EQ(factory->load_XML_profiles_file(profile_file("fastdds_network.xml").string()),
            ReturnCode_t::RETCODE_OK);
  eprosima::fastdds::dds::DomainParticipantQos site;
  EXPECT_EQ(factory->get_participant_qos_from_profile("amr_site", site), ReturnCode_t::RETCODE_OK);
  EXPECT_FALSE(site.transport().use_builtin_transports);
  ASSERT_EQ(site.transport().user_transports.size(), 2U);
  const auto udp = std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(
      site.transport().user_transports[1]);
  ASSERT_NE(udp, nullptr);
  EXPECT_EQ(udp->interfaceWhiteList, std::vector<std::string>{"eth0"});
  EXPECT_EQ(udp->maxMessageSize, 1400U) << "one Ethernet frame, as our network profile";
  EXPECT_EQ(udp->maxInitialPeersRange, 32U);
  eprosima::fastdds::dds::DomainParticipantQos local;
  ASSERT_EQ(factory->get_participant_qos_from_profile("amr_local", local),
            ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(local.wire_protocol().builtin.initialPeersList.size(), 1U);
  EXPECT_EQ(local.wire_protocol().builtin.metatrafficMulticastLocatorList.size(), 0U);
  EXPECT_EQ(local.wire_protocol().builtin.discovery_config.leaseDuration.seconds, 3);
}

TEST(Ros2TopicTable, DocsTableParsesWithRos2TypesAndKnownQos) {
  std::string error;
  const auto rows =
      w::parse_topic_table(read_file(test_support::source_dir() / "docs" / "ros2.md"), error);
  ASSERT_FALSE(rows.empty()) << error;
  std::set<std::string> names;
  for (const auto& r : rows) {
    EXPECT_TRUE(names.insert(r.ros_name).second) << "twice: " << r.ros_name;
    EXPECT_EQ(r.ros_name.front(), '/') << r.ros_name;
    EXPECT_TRUE(w::is_ros2_type_name(r.dds_type())) << r.type;
    EXPECT_TRUE(r.qos.find("reliable") != std::string::npos ||
                r.qos.find("best effort") != std::string::npos)
        << r.ros_name << ": " << r.qos;
    EXPECT_NE(r.direction.find("->"), std::string::npos) << r.ros_name << ": " << r.direction;
  }
  for (const char* n : {"/map", "/tf", "/amr_a/odom", "/amr_a/scan", "/amr_a/goal_pose",
                        "/traffic/regions", "/amr_a/plan"}) {
    EXPECT_EQ(names.count(n), 1U) << n;
  }
}

TEST(Ros2RayCaster, RangesToTheWallsOfAnEmptyRoom) {
  w::Grid g;
  g.resolution = 0.05;
  g.width = 200;
  g.height = 60;
  g.data.assign(200 * 60, 0);
  for (int y = 0; y < 60; ++y) {
    for (int x = 0; x < 200; ++x) {
      if (x == 0 || y == 0 || x == 199 || y == 59) {
        g.data[static_cast<std::size_t>(y * 200 + x)] = 100;
      }
    }
  }
  const auto r = w::cast_rays(g, 1.0, 1.5, 0.0, 0.0, M_PI / 2.0, 4, 12.0);
  EXPECT_NEAR(r[0], 8.95, 0.02);  // +x: the wall cell starts at 9.95
  EXPECT_NEAR(r[1], 1.45, 0.02);  // +y: at 2.95
  EXPECT_NEAR(r[2], 0.95, 0.02);  // -x: ends at 0.05
  EXPECT_NEAR(r[3], 1.45, 0.02);
  EXPECT_FLOAT_EQ(w::cast_rays(g, 1.0, 1.5, 0.0, 0.0, 0.0, 1, 2.0)[0], 3.0F) << "no return";
}

// --- the face, end to end ------------------------------------------------------------------

/// The witness's lidar driver: LaserScans at 10 Hz in frame amr_a/laser, ray-cast over the
/// received /map from the robot's true pose. True pose = the true start composed with the motion
/// /amr_a/odom reports since the first odom (the emulated wheels move exactly as commanded).
class Lidar {
 public:
  Lidar(w::Witness& witness, w::Grid map, Pose2 true_start, Pose2 mount)
      : writer_(witness, "rt/amr_a/scan", {false, false, 5}),
        map_(std::move(map)),
        start_(true_start),
        mount_(mount) {}
  ~Lidar() { stop(); }
  Lidar(const Lidar&) = delete;
  Lidar& operator=(const Lidar&) = delete;

  bool ok() const { return writer_.ok(); }
  void on_odom(const Odometry& o) {
    const Pose2 p = pose_of(o.pose().pose());
    std::lock_guard l(mutex_);
    if (!odom0_) {
      odom0_ = p;
    }
    odom_ = p;
  }
  Pose2 true_pose() const {
    std::lock_guard l(mutex_);
    if (!odom0_) {
      return start_;
    }
    return compose(start_, compose(inverse(*odom0_), odom_));
  }
  void start() {
    thread_ = std::thread([this] {
      while (!stop_) {
        publish();
        std::this_thread::sleep_for(100ms);
      }
    });
  }
  void stop() {
    stop_ = true;
    if (thread_.joinable()) {
      thread_.join();
    }
  }
  std::size_t sent() const { return sent_; }

 private:
  void publish() {
    constexpr int kRays = 360;
    const double inc = 2.0 * M_PI / kRays;
    const Pose2 laser = compose(true_pose(), mount_);
    LaserScan s;
    set_now(s.header().stamp());
    s.header().frame_id("amr_a/laser");
    s.angle_min(static_cast<float>(-M_PI));
    s.angle_max(static_cast<float>(-M_PI + inc * (kRays - 1)));
    s.angle_increment(static_cast<float>(inc));
    s.time_increment(0.0F);
    s.scan_time(0.1F);
    s.range_min(0.05F);
    s.range_max(12.0F);
    s.ranges(w::cast_rays(map_, laser.x, laser.y, laser.yaw, -M_PI, inc, kRays, 12.0));
    if (writer_.write(s)) {
      ++sent_;
    }
  }

  w::Writer<LaserScan, LaserScanType> writer_;
  w::Grid map_;
  Pose2 start_;
  Pose2 mount_;
  mutable std::mutex mutex_;
  std::optional<Pose2> odom0_;
  Pose2 odom_;
  std::atomic<bool> stop_{false};
  std::atomic<std::size_t> sent_{0};
  std::thread thread_;
};

class Ros2Face : public ros2_site::Site {
 protected:
  Ros2Face() : Site(13, 7) {}
  std::unique_ptr<ChildProcess> start_amrd() const { return Site::start_amrd("topic"); }
};

void check_map(const OccupancyGrid& m) {
  EXPECT_EQ(m.header().frame_id(), "map");
  EXPECT_FLOAT_EQ(m.info().resolution(), 0.05F);
  ASSERT_EQ(m.info().width(), 200U);
  ASSERT_EQ(m.info().height(), 60U);
  EXPECT_DOUBLE_EQ(m.info().origin().position().x(), 0.0);
  EXPECT_DOUBLE_EQ(m.info().origin().position().y(), 0.0);
  EXPECT_NEAR(yaw_of(m.info().origin().orientation()), 0.0, 1e-9);
  ASSERT_EQ(m.data().size(), 200U * 60U);
  int wrong = 0;
  std::string first_wrong;
  for (int row = 0; row < 60; ++row) {  // OccupancyGrid rows count from the bottom
    for (int col = 0; col < 200; ++col) {
      const int v = m.data()[static_cast<std::size_t>(row * 200 + col)];
      const int want = ros2_site::occupancy_of(ros2_site::room_cell(col, 59 - row));
      if (v != want && wrong++ == 0) {
        first_wrong = "cell (" + std::to_string(col);
        first_wrong.append(", ").append(std::to_string(row)).append(") = ");
        first_wrong.append(std::to_string(v)).append(", expected ").append(std::to_string(want));
      }
    }
  }
  EXPECT_EQ(wrong, 0) << first_wrong;
}

// What runs without the face: amrd's /amr_a/plan (nav_msgs/Path) reaches a participant made
// from config/ros2/fastdds_local.xml, so the profile meets our `local` one (discovery, shared
// memory / loopback, participant ids) and the witness's Path layout is amrd's.
TEST_F(Ros2Face, PlanOfTodayReachesAParticipantOfTheLocalXmlProfile) {
  dir_.write("traffic.yaml", "comm: {domain_id: " + std::to_string(domain_) +
                                 "}\nmap: room.yaml\nregions: regions.yaml\n"
                                 "control_socket: ctl.sock\n");
  dir_.write("robot.yaml",
             "control: {lock_memory: false, rate_hz: 50, tpdo_miss_limit: 25}\n"
             "costmap: {layers: [static, obstacle, inflation, region]}\n");
  std::string error;
  auto witness =
      w::Witness::create(profile_file("fastdds_local.xml").string(), "amr_local", domain_, error);
  ASSERT_NE(witness, nullptr) << error;
  w::Reader<Path, PathType> plan(*witness, "rt/amr_a/plan", {true, true, 1});
  ASSERT_TRUE(plan.ok());
  auto server = start_server();
  auto amrd = std::make_unique<ChildProcess>(
      std::vector<std::string>{AMR_AMRD, "--config", (dir_.path() / "robot.yaml").string(),
                               "--robot", "amr_a", "--can", "virtual", "--lidar", "none", "--pose",
                               "1,1.5,0", "--domain", std::to_string(domain_), "--rt-priority",
                               "0"},
      true);
  ASSERT_TRUE(amrd->wait_line("amrd: ready", 40s, true)) << joined(*amrd);
  int st = -1;
  const std::string reply =
      test_support::run_command(std::string(AMR_TOOL) + " ctl --domain " + std::to_string(domain_) +
                                    " goto amr_a 8.5 1.5 0 2>&1",
                                st);
  ASSERT_EQ(WEXITSTATUS(st), 0) << reply;
  const auto p = plan.wait_for(15s, [](const Path& x) { return !x.poses().empty(); });
  ASSERT_TRUE(p) << "no nav_msgs/Path on rt/amr_a/plan through the XML profile\n" << joined(*amrd);
  EXPECT_EQ(p->header().frame_id(), "map");
  EXPECT_NEAR(p->poses().back().pose().position().x(), 8.5, 0.1);
  EXPECT_NEAR(p->poses().back().pose().position().y(), 1.5, 0.1);
  EXPECT_NEAR(stamp_s(p->header().stamp()), now_s(), 15.0) << "wall-clock stamps";
  EXPECT_EQ(p->poses().front().header().frame_id(), "map");
  bool server_seen = false;
  bool plan_writer = false;
  for (const auto& e : witness->endpoints()) {
    server_seen = server_seen || e.participant == "amr_traffic_server";
    plan_writer = plan_writer || (e.writer && e.topic == "rt/amr_a/plan" &&
                                  e.type == "nav_msgs::msg::dds_::Path_" &&
                                  e.participant.find("amr_a") != std::string::npos);
  }
  EXPECT_TRUE(server_seen) << "discovery never named the server's participant";
  EXPECT_TRUE(plan_writer) << "no announced writer of rt/amr_a/plan from amrd";
  EXPECT_EQ(amrd->signal_and_wait(SIGINT, 20s), 0) << joined(*amrd);
}

TEST_F(Ros2Face, RvizLidarDriverAndGoalToolsWorkWithServerAndAmrdAndTheTableMatches) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string error;
  auto witness =
      w::Witness::create(profile_file("fastdds_local.xml").string(), "amr_local", domain_, error);
  ASSERT_NE(witness, nullptr) << error;
  const w::Qos latched{true, true, 1};
  w::Reader<OccupancyGrid, OccupancyGridType> map(*witness, "rt/map", latched);
  w::Reader<OccupancyGrid, OccupancyGridType> keepout(*witness, "rt/keepout_filter_mask", latched);
  w::Reader<OccupancyGrid, OccupancyGridType> lanes(*witness, "rt/lane_filter_mask", latched);
  w::Reader<FilterInfo, FilterInfoType> keepout_info(*witness, "rt/keepout_filter_info", latched);
  w::Reader<FilterInfo, FilterInfoType> lane_info(*witness, "rt/lane_filter_info", latched);
  w::Reader<MarkerArray, MarkerArrayType> regions(*witness, "rt/traffic/regions", latched, 1000);
  w::Reader<OccupancyGrid, OccupancyGridType> global(*witness, "rt/amr_a/global_costmap/costmap",
                                                     latched);
  w::Reader<OccupancyGrid, OccupancyGridType> local(*witness, "rt/amr_a/local_costmap/costmap",
                                                    latched);
  w::Reader<PoseCov, PoseCovType> amcl(*witness, "rt/amr_a/amcl_pose", {true, true, 1}, 1000);
  w::Reader<Odometry, OdometryType> odom(*witness, "rt/amr_a/odom", {true, false, 10});
  w::Reader<TFMessage, TFMessageType> tf(*witness, "rt/tf", {true, false, 100}, 200);
  w::Reader<Path, PathType> plan(*witness, "rt/amr_a/plan", {true, true, 1});
  w::Writer<TFMessage, TFMessageType> tf_static(*witness, "rt/tf_static", {true, true, 1});
  w::Writer<PoseCov, PoseCovType> initialpose(*witness, "rt/amr_a/initialpose", {true, false, 10});
  w::Writer<PoseStamped, PoseStampedType> goal_pose(*witness, "rt/amr_a/goal_pose",
                                                    {true, false, 10});
  ASSERT_TRUE(map.ok() && keepout.ok() && lanes.ok() && keepout_info.ok() && lane_info.ok() &&
              regions.ok() && global.ok() && local.ok() && amcl.ok() && odom.ok() && tf.ok() &&
              plan.ok() && tf_static.ok() && initialpose.ok() && goal_pose.ok());

  // The lidar's mounting, as a ROS 2 static transform publisher would send it.
  const Pose2 mount{0.1, 0.0, 0.0};
  {
    TFMessage m;
    geometry_msgs::msg::dds_::TransformStamped_ t;
    set_now(t.header().stamp());
    t.header().frame_id("amr_a/base_link");
    t.child_frame_id("amr_a/laser");
    t.transform().translation().x(mount.x);
    set_yaw(t.transform().rotation(), 0.0);
    m.transforms().push_back(t);
    ASSERT_TRUE(tf_static.write(m));
  }

  // --- the server: map, masks, filter infos, regions ---
  auto server = start_server();
  const auto got_map = map.wait_for(20s);
  ASSERT_TRUE(got_map) << "no nav_msgs/OccupancyGrid on rt/map from amr-traffic-server\n"
                       << joined(*server);
  check_map(*got_map);

  const auto km = keepout.wait_for(10s);
  ASSERT_TRUE(km) << "no /keepout_filter_mask";
  EXPECT_EQ(km->header().frame_id(), "map");
  EXPECT_EQ(km->info().width(), 200U);
  EXPECT_EQ(km->info().height(), 60U);
  EXPECT_EQ(cell_at(*km, 2.5, 2.5), 100) << "inside the keep-out box";
  EXPECT_EQ(cell_at(*km, 1.0, 1.5), 0) << "outside it";
  EXPECT_EQ(cell_at(*km, 8.0, 2.5), 0);
  for (const auto v : km->data()) {
    ASSERT_TRUE(v == 0 || v == 100 || v == -1) << "keep-out mask value " << static_cast<int>(v);
  }
  const auto lm = lanes.wait_for(10s);
  ASSERT_TRUE(lm) << "no /lane_filter_mask";
  EXPECT_EQ(lm->header().frame_id(), "map");
  EXPECT_EQ(cell_at(*lm, 8.0, 2.5), 25) << "90 deg / 3.6 = 25";
  EXPECT_EQ(cell_at(*lm, 1.0, 1.5), -1) << "no lane";
  for (const auto v : lm->data()) {
    ASSERT_TRUE(v == -1 || (v >= 0 && v < 100)) << "lane mask value " << static_cast<int>(v);
  }
  const auto ki = keepout_info.wait_for(10s);
  ASSERT_TRUE(ki) << "no /keepout_filter_info";
  EXPECT_EQ(ki->type(), 0);
  EXPECT_NE(ki->filter_mask_topic().find("keepout_filter_mask"), std::string::npos)
      << ki->filter_mask_topic();
  EXPECT_FLOAT_EQ(ki->base(), 0.0F);
  EXPECT_FLOAT_EQ(ki->multiplier(), 1.0F);
  const auto li = lane_info.wait_for(10s);
  ASSERT_TRUE(li) << "no /lane_filter_info";
  EXPECT_EQ(li->type(), 100);
  EXPECT_NE(li->filter_mask_topic().find("lane_filter_mask"), std::string::npos)
      << li->filter_mask_topic();
  EXPECT_FLOAT_EQ(li->base(), 0.0F);
  EXPECT_FLOAT_EQ(li->multiplier(), 3.6F);
  std::printf(
      "filter infos: keepout type %d mask \"%s\" base %g multiplier %g; lane type %d mask "
      "\"%s\" base %g multiplier %g\n",
      ki->type(), ki->filter_mask_topic().c_str(), static_cast<double>(ki->base()),
      static_cast<double>(ki->multiplier()), li->type(), li->filter_mask_topic().c_str(),
      static_cast<double>(li->base()), static_cast<double>(li->multiplier()));

  const auto ra = regions.wait_for(10s);
  ASSERT_TRUE(ra) << "no /traffic/regions";
  ASSERT_FALSE(ra->markers().empty());
  EXPECT_EQ(ra->markers().front().action(), kMarkerDeleteAll) << "DELETEALL first";
  bool strip = false;
  bool label = false;
  std::string gate_strip_ns;
  std::string summary;  // what the server sent, for the failure message and the log
  const std::set<std::pair<long, long>> gate_corners{{40, 3}, {60, 3}, {60, 27}, {40, 27}};
  for (const auto& m : ra->markers()) {
    summary.append(m.ns()).append("/").append(std::to_string(m.id()));
    summary.append(" type ").append(std::to_string(m.type())).append(" action ");
    summary.append(std::to_string(m.action())).append(" points ");
    summary.append(std::to_string(m.points().size())).append(" \"").append(m.text()).append("\"\n");
    if (m.type() == kMarkerLineStrip && m.action() == 0) {
      EXPECT_EQ(m.header().frame_id(), "map");
      EXPECT_GT(m.color().a(), 0.0F);
      // The gate polygon's four corners, closed: every vertex is one of them. (Another strip,
      // the region's inflation outline, may be there too.)
      std::set<std::pair<long, long>> corners;
      for (const auto& p : m.points()) {
        corners.insert({std::lround(p.x() * 10), std::lround(p.y() * 10)});
      }
      if (corners == gate_corners && m.points().size() >= 5) {
        strip = true;
        gate_strip_ns = m.ns();
      }
    }
    if (m.type() == kMarkerTextViewFacing) {
      label = true;
      EXPECT_EQ(m.text().rfind("gate: ", 0), 0U) << m.text();
      // "<id>: <holder> | queue: ..."; a free region with nobody waiting may say just that.
      EXPECT_TRUE(m.text().find(" | queue: ") != std::string::npos || m.text() == "gate: free")
          << m.text();
    }
  }
  std::printf("/traffic/regions at start:\n%s", summary.c_str());
  EXPECT_TRUE(strip) << "no closed LINE_STRIP through the gate polygon's corners:\n" << summary;
  EXPECT_TRUE(label) << "no TEXT_VIEW_FACING label";

  // --- the lidar driver, then amrd ---
  const Pose2 true_start{1.3, 1.5, 0.0};  // amrd is told 1,1.5,0: 0.3 m off
  Lidar lidar(*witness, grid_of(*got_map), true_start, mount);
  ASSERT_TRUE(lidar.ok());
  odom.set_callback([&lidar](const Odometry& o) { lidar.on_odom(o); });
  const w::CallbackReset odom_reset(odom);
  lidar.start();
  auto amrd = start_amrd();
  ASSERT_TRUE(amrd->wait_line("amrd: ready", 40s, true)) << joined(*amrd);

  const auto o = odom.wait_for(10s);
  ASSERT_TRUE(o) << "no /amr_a/odom";
  EXPECT_EQ(o->header().frame_id(), "amr_a/odom");
  EXPECT_EQ(o->child_frame_id(), "amr_a/base_link");

  // /tf: map -> amr_a/odom and amr_a/odom -> amr_a/base_link, stamped now.
  auto has_tf = [](const TFMessage& m, const char* parent, const char* child) {
    return std::any_of(m.transforms().begin(), m.transforms().end(), [&](const auto& t) {
      return t.header().frame_id() == parent && t.child_frame_id() == child;
    });
  };
  for (const auto& [parent, child] :
       {std::pair{"map", "amr_a/odom"}, std::pair{"amr_a/odom", "amr_a/base_link"}}) {
    const auto m = tf.wait_for(5s, [&](const TFMessage& x) { return has_tf(x, parent, child); });
    ASSERT_TRUE(m) << "no /tf " << parent << " -> " << child;
    for (const auto& t : m->transforms()) {
      EXPECT_NEAR(stamp_s(t.header().stamp()), now_s(), 1.0) << t.child_frame_id();
    }
  }

  const auto gc = global.wait_for(10s);
  ASSERT_TRUE(gc) << "no /amr_a/global_costmap/costmap";
  const auto lc = local.wait_for(10s);
  ASSERT_TRUE(lc) << "no /amr_a/local_costmap/costmap";
  for (const auto* c : {&*gc, &*lc}) {
    EXPECT_EQ(c->header().frame_id(), "map");
    EXPECT_GT(c->info().resolution(), 0.0F);
    ASSERT_EQ(c->data().size(), std::size_t{c->info().width()} * c->info().height());
    for (const auto v : c->data()) {
      ASSERT_TRUE(v >= -1 && v <= 100) << "Nav2 costs are -1, 0..100: " << static_cast<int>(v);
    }
  }
  EXPECT_FLOAT_EQ(gc->info().resolution(), 0.05F);
  EXPECT_EQ(gc->info().width(), 200U);
  EXPECT_EQ(gc->info().height(), 60U);
  EXPECT_EQ(cell_at(*gc, 0.02, 1.5), 100) << "the wall is lethal";
  EXPECT_GE(cell_at(*gc, 0.12, 1.5), 99) << "inscribed next to it";
  EXPECT_EQ(cell_at(*gc, 2.5, 1.5), 0) << "free space, 1.5 m from the walls";
  EXPECT_EQ(cell_at(*lc, 2.5, 1.5), 0) << "free space in the local window";
  EXPECT_EQ(cell_at(*gc, 9.6, 2.7), -1) << "the map's unknown patch";

  // --- rviz2's "2D Pose Estimate": the true pose, 0.3 m from where amrd was told ---
  {
    PoseCov p;
    set_now(p.header().stamp());
    p.header().frame_id("map");
    p.pose().pose().position().x(true_start.x);
    p.pose().pose().position().y(true_start.y);
    set_yaw(p.pose().pose().orientation(), true_start.yaw);
    p.pose().covariance()[0] = 0.0025;
    p.pose().covariance()[7] = 0.0025;
    p.pose().covariance()[35] = 0.005;
    ASSERT_TRUE(initialpose.write(p));
  }
  const auto set = amcl.wait_for(10s, [&](const PoseCov& p) {
    return distance(pose_of(p.pose().pose()), true_start.x, true_start.y) < 0.15;
  });
  ASSERT_TRUE(set) << "amcl_pose never moved to the initial pose; last "
                   << (amcl.last() ? std::to_string(amcl.last()->pose().pose().position().x())
                                   : "none")
                   << "\n"
                   << joined(*amrd);
  EXPECT_EQ(set->header().frame_id(), "map");
  const auto& cov = set->pose().covariance();
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) {
      EXPECT_DOUBLE_EQ(cov[static_cast<std::size_t>(r * 6 + c)],
                       cov[static_cast<std::size_t>(c * 6 + r)])
          << "symmetric at " << r << "," << c;
      if (r >= 2 && r <= 4) {
        EXPECT_EQ(cov[static_cast<std::size_t>(r * 6 + c)], 0.0) << "z / roll / pitch row " << r;
      }
    }
  }
  EXPECT_GT(cov[0], 0.0);
  EXPECT_GT(cov[7], 0.0);
  EXPECT_GT(cov[35], 0.0);

  // --- a goal in frame "odom" is refused: the robot stays, amrd says why ---
  const std::size_t lines_before = amrd->lines().size();
  const Pose2 before = lidar.true_pose();
  {
    PoseStamped g;
    set_now(g.header().stamp());
    g.header().frame_id("odom");
    g.pose().position().x(5.0);
    g.pose().position().y(1.5);
    set_yaw(g.pose().orientation(), 0.0);
    ASSERT_TRUE(goal_pose.write(g));
  }
  std::this_thread::sleep_for(2s);
  EXPECT_LT(distance(lidar.true_pose(), before.x, before.y), 0.02) << "it moved for an odom goal";
  {
    const auto lines = amrd->lines();
    bool said = false;
    for (std::size_t i = lines_before; i < lines.size(); ++i) {
      said = said || (lines[i].find("goal") != std::string::npos &&
                      lines[i].find("odom") != std::string::npos);
    }
    EXPECT_TRUE(said) << "amrd's log does not say why the odom goal was refused:\n"
                      << joined(*amrd);
  }

  // --- rviz2's "2D Goal Pose" on the other side of the gate ---
  const Pose2 goal{8.5, 1.5, 0.0};
  {
    PoseStamped g;
    set_now(g.header().stamp());
    g.header().frame_id("map");
    g.pose().position().x(goal.x);
    g.pose().position().y(goal.y);
    set_yaw(g.pose().orientation(), goal.yaw);
    ASSERT_TRUE(goal_pose.write(g));
  }
  std::mutex labels_mutex;
  std::vector<std::string> labels;  // each distinct gate label, in order
  std::map<std::string, std::array<float, 3>> colour_by_label;  // the gate polygon's colour
  const std::string ros_ns_of_gate = gate_strip_ns;
  bool held_by_amr_a = false;
  regions.set_callback([&](const MarkerArray& m) {
    const std::lock_guard l(labels_mutex);
    for (const auto& k : m.markers()) {
      if (k.type() != kMarkerTextViewFacing) {
        continue;
      }
      if (labels.empty() || labels.back() != k.text()) {
        labels.push_back(k.text());
      }
      for (const auto& strip_marker : m.markers()) {
        if (strip_marker.type() == kMarkerLineStrip && strip_marker.ns() == ros_ns_of_gate) {
          const auto& c = strip_marker.color();
          colour_by_label[k.text()] = {c.r(), c.g(), c.b()};
        }
      }
      held_by_amr_a = held_by_amr_a || k.text().rfind("gate: amr_a", 0) == 0;
    }
  });
  const w::CallbackReset regions_reset(regions);
  const auto p = plan.wait_for(15s, [](const Path& x) { return !x.poses().empty(); });
  ASSERT_TRUE(p) << "no Path on /amr_a/plan\n" << joined(*amrd);
  EXPECT_EQ(p->header().frame_id(), "map");
  EXPECT_NEAR(p->poses().back().pose().position().x(), goal.x, 0.1);
  EXPECT_NEAR(p->poses().back().pose().position().y(), goal.y, 0.1);
  // map -> odom -> base_link from /tf (10 Hz); amcl_pose comes only with a new estimate, and
  // AMCL, as Nav2's, updates only after some motion, so its last one can be short of the stop.
  auto tf_pose = [&tf]() -> std::optional<Pose2> {
    std::optional<Pose2> map_odom;
    std::optional<Pose2> odom_base;
    for (const auto& m : tf.all()) {
      for (const auto& t : m.transforms()) {
        const Pose2 q{t.transform().translation().x(), t.transform().translation().y(),
                      yaw_of(t.transform().rotation())};
        if (t.header().frame_id() == "map" && t.child_frame_id() == "amr_a/odom") {
          map_odom = q;
        } else if (t.header().frame_id() == "amr_a/odom" &&
                   t.child_frame_id() == "amr_a/base_link") {
          odom_base = q;
        }
      }
    }
    if (!map_odom || !odom_base) {
      return std::nullopt;
    }
    return compose(*map_odom, *odom_base);
  };
  bool arrived = false;
  for (const auto by = std::chrono::steady_clock::now() + 45s;
       !arrived && std::chrono::steady_clock::now() < by;) {
    std::this_thread::sleep_for(100ms);
    const auto q = tf_pose();
    arrived = q && distance(*q, goal.x, goal.y) < 0.3;
  }
  ASSERT_TRUE(arrived) << "the /tf pose never within 0.3 m of the goal; true pose x="
                       << lidar.true_pose().x << "\n"
                       << joined(*amrd);
  std::this_thread::sleep_for(1s);
  EXPECT_LT(distance(lidar.true_pose(), goal.x, goal.y), 0.3) << "the true pose is not there";
  // The scans come from 0.1 m ahead of the base (/tf_static): a localizer that ignored the
  // mounting would sit about that far off the truth.
  EXPECT_LT(distance(*tf_pose(), lidar.true_pose().x, lidar.true_pose().y), 0.07)
      << "/tf pose vs the true pose";
  const auto last_amcl = amcl.last();
  ASSERT_TRUE(last_amcl);
  const Pose2 amcl_end = pose_of(last_amcl->pose().pose());
  EXPECT_LT(distance(amcl_end, goal.x, goal.y), 0.5)
      << "last amcl_pose (" << amcl_end.x << ", " << amcl_end.y << ")";
  std::printf(
      "goal (%.2f, %.2f): /tf (%.3f, %.3f), last amcl_pose (%.3f, %.3f), true (%.3f, %.3f)\n",
      goal.x, goal.y, tf_pose()->x, tf_pose()->y, amcl_end.x, amcl_end.y, lidar.true_pose().x,
      lidar.true_pose().y);
  std::this_thread::sleep_for(1s);
  const auto last_regions = regions.last();
  bool free_after = false;
  if (last_regions) {
    for (const auto& k : last_regions->markers()) {
      if (k.type() == kMarkerTextViewFacing && k.text().rfind("gate: ", 0) == 0) {
        free_after = k.text().rfind("gate: amr_a", 0) != 0;
      }
    }
  }
  {
    const std::lock_guard l(labels_mutex);
    for (const auto& t : labels) {
      const auto c = colour_by_label[t];
      std::printf("gate label: \"%s\", polygon colour (%.2f, %.2f, %.2f)\n", t.c_str(), c[0], c[1],
                  c[2]);
    }
    if (colour_by_label.count("gate: free") != 0 && held_by_amr_a) {
      for (const auto& [t, c] : colour_by_label) {
        if (t.rfind("gate: amr_a", 0) == 0) {
          EXPECT_NE(c, colour_by_label["gate: free"]) << "coloured by state: held and free alike";
        }
      }
    }
  }
  regions.set_callback({});
  // The route from (1, 1.5) to (8.5, 1.5) crosses the gate: its label must have named amr_a,
  // in the held colour, and shown it free again afterwards.
  EXPECT_TRUE(held_by_amr_a && free_after)
      << "the gate's label did not go amr_a, then free: "
      << (last_regions && !last_regions->markers().empty() ? last_regions->markers().back().text()
                                                           : std::string("none"));

  // --- docs/ros2.md's topic table against DDS discovery ---
  const auto rows =
      w::parse_topic_table(read_file(test_support::source_dir() / "docs" / "ros2.md"), error);
  ASSERT_FALSE(rows.empty()) << error;
  const auto endpoints = witness->endpoints();
  auto process_of = [](const std::string& participant) -> std::string {
    if (participant.find("traffic_server") != std::string::npos) {
      return "server";
    }
    if (participant.find("amr_a") != std::string::npos) {
      return "amrd";
    }
    return {};
  };
  for (const auto& r : rows) {
    bool found = false;
    std::string seen;
    for (const auto& e : endpoints) {
      if (e.topic != r.dds_topic() || e.writer != r.written_by_process()) {
        continue;
      }
      seen.append(e.participant).append(" ").append(e.type).append("; ");
      if (e.type == r.dds_type() && process_of(e.participant) == r.process()) {
        found = true;
        EXPECT_EQ(e.reliable, r.reliable()) << r.ros_name << ": " << r.qos;
        EXPECT_EQ(e.transient_local, r.transient_local()) << r.ros_name << ": " << r.qos;
      }
    }
    EXPECT_TRUE(found) << r.ros_name << " (" << r.type << ", " << r.direction << "): no such "
                       << (r.written_by_process() ? "writer" : "reader") << " announced by "
                       << r.process() << "; seen on the topic: " << seen;
  }
  for (const auto& e : endpoints) {
    const std::string proc = process_of(e.participant);
    if (proc.empty() || !w::is_ros2_type_name(e.type) || e.topic.rfind("rt/", 0) != 0) {
      continue;
    }
    std::printf("announced: %-6s %-6s %-34s %-46s %s, %s\n", proc.c_str(),
                e.writer ? "writer" : "reader", e.topic.c_str(), e.type.c_str(),
                e.reliable ? "reliable" : "best effort",
                e.transient_local ? "transient local" : "volatile");
    const bool listed = std::any_of(rows.begin(), rows.end(), [&](const w::TableRow& r) {
      return r.dds_topic() == e.topic && r.dds_type() == e.type &&
             r.written_by_process() == e.writer && r.process() == proc;
    });
    EXPECT_TRUE(listed) << proc << " announces a " << (e.writer ? "writer" : "reader") << " of "
                        << e.topic << " (" << e.type << ") that docs/ros2.md's table lacks";
  }

  lidar.stop();
  EXPECT_EQ(amrd->signal_and_wait(SIGINT, 20s), 0) << joined(*amrd);
  EXPECT_EQ(server->signal_and_wait(SIGINT, 10s), 0) << joined(*server);
  const auto wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  RecordProperty("wall_time_s", std::to_string(wall));
  std::printf("ros2 face: %zu scans sent, wall time %.1f s\n", lidar.sent(), wall);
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
