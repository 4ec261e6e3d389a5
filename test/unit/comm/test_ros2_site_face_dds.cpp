// The traffic server's ROS 2 face over real Fast DDS: plain DataReaders of the ROS 2 types,
// made with the eProsima API as a ROS 2 tool would (not our Reader template), read what
// DdsServerPort writes with comm.ros2 on; robots and the dashboard still get our own map;
// with the face off nothing of it exists.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "amr/comm/dds_ports.hpp"
#include "amr/comm/participant.hpp"
#include "amr/msg/amr_msgsPubSubTypes.h"
#include "amr/msg/ros2_msgsPubSubTypes.h"
#include "ros2_face_test_support.hpp"
#include "ros2_region_markers.hpp"
#include "ros2_wire.hpp"

namespace amr::comm {
namespace {

using namespace std::chrono_literals;
namespace dds = eprosima::fastdds::dds;
using OccupancyGrid = nav_msgs::msg::dds_::OccupancyGrid_;
using FilterInfo = nav2_msgs::msg::dds_::CostmapFilterInfo_;
using MarkerArray = visualization_msgs::msg::dds_::MarkerArray_;
using testing::find;
using testing::same_colour;
using testing::site_regions;

/// Domain ids 30..39 are this file's: below test/unit/comm/port_harness.hpp's 40..229 and
/// above the fixed ids other tests and the tools' defaults use (0, 3, 7, 12). Offset by the
/// process id so a release and a sanitizer run at the same time do not meet.
int face_domain(int which) {
  return 30 + which * 5 + static_cast<int>(::getpid()) % 5;
}

/// A DomainParticipant of its own with a ROS 2 tool's view of the topics, made directly
/// with the eProsima API (our Reader template is not involved).
class RosTool {
 public:
  explicit RosTool(const config::CommConfig& comm) {
    auto qos = participant_qos(comm, "rviz2");
    EXPECT_TRUE(qos.ok()) << qos.error().message;
    participant_ =
        dds::DomainParticipantFactory::get_instance()->create_participant(comm.domain_id, *qos);
    EXPECT_NE(participant_, nullptr);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  }
  ~RosTool() {
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  RosTool(const RosTool&) = delete;
  RosTool& operator=(const RosTool&) = delete;

  /// rviz2's reliable, transient-local subscription (keep last `depth`). rmw_fastrtps sizes
  /// the history to each sample, as unbounded sequences (a map) need.
  template <class PubSubT>
  dds::DataReader* reader(const std::string& topic_name, int depth = 1) {
    dds::TypeSupport type(new PubSubT());
    type.register_type(participant_);
    auto* topic =
        participant_->create_topic(topic_name, type.get_type_name(), dds::TOPIC_QOS_DEFAULT);
    if (topic == nullptr) {
      ADD_FAILURE() << "cannot create " << topic_name;
      return nullptr;
    }
    dds::DataReaderQos q = dds::DATAREADER_QOS_DEFAULT;
    q.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    q.durability().kind = dds::TRANSIENT_LOCAL_DURABILITY_QOS;
    q.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = depth;
    q.endpoint().history_memory_policy =
        eprosima::fastrtps::rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    return subscriber_->create_datareader(topic, q);
  }

 private:
  dds::DomainParticipant* participant_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
};

/// The next sample of `reader` within `timeout`, or nullopt.
template <class MsgT>
std::optional<MsgT> next(dds::DataReader* reader, std::chrono::milliseconds timeout = 10s) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    MsgT msg;
    dds::SampleInfo info;
    while (reader->take_next_sample(&msg, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data) {
        return msg;
      }
    }
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline) {
      return std::nullopt;
    }
    const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline - now);
    reader->wait_for_unread_message(
        eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(left.count() / 1'000'000'000),
                                       static_cast<std::uint32_t>(left.count() % 1'000'000'000)));
  }
}

int matched_writers(dds::DataReader* reader) {
  dds::SubscriptionMatchedStatus s;
  reader->get_subscription_matched_status(s);
  return s.current_count;
}

core::GridGeometry site_geometry() {
  core::GridGeometry g;
  g.width = 40;
  g.height = 20;
  g.resolution_m = 0.1;
  g.origin = {1.5, -2.0, 0.3};
  return g;
}

Grid8Sample site_map() {
  Grid8Sample s{core::Grid<std::uint8_t>(site_geometry(), 0), 3, 2'000'000'000};
  s.grid.at({0, 0}) = 254;
  s.grid.at({1, 0}) = 255;
  s.grid.at({2, 0}) = 127;
  return s;
}

Grid8Sample site_keepout() {
  Grid8Sample s{core::Grid<std::uint8_t>(site_geometry(), 0), 1, 2'000'000'000};
  s.grid.at({5, 5}) = 254;
  s.grid.at({6, 5}) = 255;
  return s;
}

Grid16Sample site_lanes() {
  Grid16Sample s{core::Grid<std::uint16_t>(site_geometry(), 65535), 1, 2'000'000'000};
  s.grid.at({3, 2}) = 9000;
  s.grid.at({4, 2}) = 35999;
  return s;
}

/// Publishes the site as amr-traffic-server does at start: maps, regions, then region state.
void publish_site(ServerPort& server) {
  ASSERT_TRUE(server.publish_map(site_map()).ok());
  ASSERT_TRUE(server.publish_prohibition_mask(site_keepout()).ok());
  ASSERT_TRUE(server.publish_lane_mask(site_lanes()).ok());
  ASSERT_TRUE(server.publish_regions({site_regions(), 1, 2'000'000'000}).ok());
  std::vector<traffic::RegionStatus> states(4);
  for (std::size_t i = 0; i < states.size(); ++i) {
    states[i].region_id = site_regions()[i].id;
  }
  states[0].holder = "amr_a";
  states[0].queue = {"amr_b"};
  ASSERT_TRUE(server.publish_region_state(states, 2'000'000'000).ok());
}

/// Receives /map through a RobotPort or SitePort.
struct MapCatcher {
  std::mutex mutex;
  std::optional<Grid8Sample> map;
  RobotHandlers handlers() {
    RobotHandlers h;
    h.on_map = [this](const Grid8Sample& m) {
      std::lock_guard lock(mutex);
      map = m;
    };
    return h;
  }
  bool wait(std::chrono::milliseconds timeout = 10s) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      {
        std::lock_guard lock(mutex);
        if (map) {
          return true;
        }
      }
      std::this_thread::sleep_for(20ms);
    }
    return false;
  }
};

config::CommConfig face_config(int domain, bool on) {
  config::CommConfig c = config::server_comm_defaults();  // namespace: the root
  c.domain_id = domain;
  c.ros2.enabled = on;
  return c;
}

TEST(Ros2SiteFaceDds, PlainRosReadersGetTheSiteAndOurOwnMapMovesToAmrMap) {
  const auto comm = face_config(face_domain(0), true);
  auto server = make_dds_server_port(comm, "amr_traffic_server");
  ASSERT_TRUE(server.ok()) << server.error().message;
  ASSERT_TRUE((*server)->start({}).ok());
  publish_site(**server);

  // Late joiners: everything was written before these readers exist.
  RosTool rviz(comm);
  auto* map_r = rviz.reader<nav_msgs::msg::dds_::OccupancyGrid_PubSubType>("rt/map");
  auto* keep_r =
      rviz.reader<nav_msgs::msg::dds_::OccupancyGrid_PubSubType>("rt/keepout_filter_mask");
  auto* keep_info_r =
      rviz.reader<nav2_msgs::msg::dds_::CostmapFilterInfo_PubSubType>("rt/keepout_filter_info");
  auto* lane_r = rviz.reader<nav_msgs::msg::dds_::OccupancyGrid_PubSubType>("rt/lane_filter_mask");
  auto* lane_info_r =
      rviz.reader<nav2_msgs::msg::dds_::CostmapFilterInfo_PubSubType>("rt/lane_filter_info");
  auto* regions_r =
      rviz.reader<visualization_msgs::msg::dds_::MarkerArray_PubSubType>("rt/traffic/regions");
  // Our own Grid8 type has left rt/map: one name, one type. (A participant has one type per
  // topic name: another one asks.)
  RosTool spy(comm);
  auto* own_on_ros_name = spy.reader<msg::Grid8PubSubType>("rt/map");
  auto* own_moved = spy.reader<msg::Grid8PubSubType>("rt/amr/map");
  for (auto* r :
       {map_r, keep_r, keep_info_r, lane_r, lane_info_r, regions_r, own_on_ros_name, own_moved}) {
    ASSERT_NE(r, nullptr);
  }

  const auto map = next<OccupancyGrid>(map_r);
  ASSERT_TRUE(map.has_value()) << "no nav_msgs/OccupancyGrid on rt/map";
  EXPECT_EQ(map->header().frame_id(), "map");
  EXPECT_EQ(map->info().width(), 40U);
  EXPECT_EQ(map->info().height(), 20U);
  EXPECT_FLOAT_EQ(map->info().resolution(), 0.1F);
  EXPECT_DOUBLE_EQ(map->info().origin().position().x(), 1.5);
  EXPECT_NEAR(yaw_of(map->info().origin().orientation()), 0.3, 1e-12);
  ASSERT_EQ(map->data().size(), 800U);
  EXPECT_EQ(map->data()[0], 100);
  EXPECT_EQ(map->data()[1], -1);
  EXPECT_EQ(map->data()[2], 50);
  EXPECT_EQ(map->data()[3], 0);

  const auto keep = next<OccupancyGrid>(keep_r);
  ASSERT_TRUE(keep.has_value());
  ASSERT_EQ(keep->data().size(), 800U);
  EXPECT_EQ(keep->data()[5 * 40 + 5], 100);
  EXPECT_EQ(keep->data()[5 * 40 + 6], -1);
  EXPECT_EQ(keep->data()[0], 0);
  const auto keep_info = next<FilterInfo>(keep_info_r);
  ASSERT_TRUE(keep_info.has_value());
  EXPECT_EQ(keep_info->type(), 0);
  EXPECT_EQ(keep_info->filter_mask_topic(), "/keepout_filter_mask");
  EXPECT_FLOAT_EQ(keep_info->base(), 0.0F);
  EXPECT_FLOAT_EQ(keep_info->multiplier(), 1.0F);

  const auto lane = next<OccupancyGrid>(lane_r);
  ASSERT_TRUE(lane.has_value());
  ASSERT_EQ(lane->data().size(), 800U);
  EXPECT_EQ(lane->data()[2 * 40 + 3], 25);
  EXPECT_EQ(lane->data()[2 * 40 + 4], 0);
  EXPECT_EQ(lane->data()[0], -1);
  const auto lane_info = next<FilterInfo>(lane_info_r);
  ASSERT_TRUE(lane_info.has_value());
  EXPECT_EQ(lane_info->type(), 100);
  EXPECT_EQ(lane_info->filter_mask_topic(), "/lane_filter_mask");
  EXPECT_FLOAT_EQ(lane_info->base(), 0.0F);
  EXPECT_FLOAT_EQ(lane_info->multiplier(), 3.6F);

  const auto markers = next<MarkerArray>(regions_r);
  ASSERT_TRUE(markers.has_value());
  ASSERT_FALSE(markers->markers().empty());
  EXPECT_EQ(markers->markers()[0].action(), kMarkerDeleteAll);
  ASSERT_NE(find(*markers, kLabelsNs, 0), nullptr);
  EXPECT_EQ(find(*markers, kLabelsNs, 0)->text(), "gate: amr_a | queue: amr_b")
      << "the late joiner sees the newest state";
  EXPECT_TRUE(same_colour(find(*markers, kRegionsNs, 0)->color(), shade_colour(RegionShade::held)));

  // A state change redraws; the same state again does not.
  std::vector<traffic::RegionStatus> states(4);
  for (std::size_t i = 0; i < states.size(); ++i) {
    states[i].region_id = site_regions()[i].id;
  }
  states[1] = {"dock", "amr_c", true, false, {}};
  ASSERT_TRUE((*server)->publish_region_state(states, 3'000'000'000).ok());
  const auto changed = next<MarkerArray>(regions_r);
  ASSERT_TRUE(changed.has_value());
  EXPECT_EQ(changed->markers()[0].action(), kMarkerDeleteAll);
  EXPECT_EQ(find(*changed, kLabelsNs, 0)->text(), "gate: free");
  EXPECT_EQ(find(*changed, kLabelsNs, 1)->text(), "dock: amr_c");
  EXPECT_TRUE(same_colour(find(*changed, kRegionsNs, 1)->color(), shade_colour(RegionShade::lost)));
  ASSERT_TRUE((*server)->publish_region_state(states, 4'000'000'000).ok());
  EXPECT_FALSE(next<MarkerArray>(regions_r, 500ms).has_value()) << "unchanged state redrawn";

  // What our own converter refuses reaches no ROS 2 tool either.
  auto bad_geometry = site_geometry();
  bad_geometry.resolution_m = std::nan("");
  EXPECT_FALSE((*server)->publish_map({core::Grid<std::uint8_t>(bad_geometry), 4, 0}).ok());
  EXPECT_FALSE(next<OccupancyGrid>(map_r, 300ms).has_value()) << "a map the robots never got";

  // Our own map for the robots, now on rt/amr/map.
  EXPECT_TRUE(next<msg::Grid8>(own_moved).has_value());
  EXPECT_EQ(matched_writers(own_on_ros_name), 0);

  // A robot and the dashboard with the face on still get our map (from rt/amr/map).
  auto robot = make_dds_robot_port(comm, "amr_a");
  ASSERT_TRUE(robot.ok()) << robot.error().message;
  MapCatcher robot_map;
  ASSERT_TRUE((*robot)->start(robot_map.handlers()).ok());
  auto site = make_dds_site_port(comm, "amr_dashboard");
  ASSERT_TRUE(site.ok()) << site.error().message;
  MapCatcher site_map_seen;
  ASSERT_TRUE((*site)->start(site_map_seen.handlers()).ok());
  ASSERT_TRUE(robot_map.wait());
  ASSERT_TRUE(site_map_seen.wait());
  for (MapCatcher* c : {&robot_map, &site_map_seen}) {
    std::lock_guard lock(c->mutex);
    EXPECT_EQ(c->map->version, 3U);
    EXPECT_EQ(c->map->grid.at({0, 0}), 254) << "our own cost values, not the ROS ones";
    EXPECT_EQ(c->map->grid.at({1, 0}), 255);
  }
}

TEST(Ros2SiteFaceDds, OffNoRosTopicExistsAndOurMapStaysOnRtMap) {
  const auto comm = face_config(face_domain(1), false);
  auto server = make_dds_server_port(comm, "amr_traffic_server");
  ASSERT_TRUE(server.ok()) << server.error().message;
  ASSERT_TRUE((*server)->start({}).ok());
  publish_site(**server);

  RosTool rviz(comm);
  auto* keep_r =
      rviz.reader<nav_msgs::msg::dds_::OccupancyGrid_PubSubType>("rt/keepout_filter_mask");
  auto* regions_r =
      rviz.reader<visualization_msgs::msg::dds_::MarkerArray_PubSubType>("rt/traffic/regions");
  auto* ros_map_r = rviz.reader<nav_msgs::msg::dds_::OccupancyGrid_PubSubType>("rt/map");
  RosTool spy(comm);
  auto* own_r = spy.reader<msg::Grid8PubSubType>("rt/map");
  for (auto* r : {keep_r, regions_r, ros_map_r, own_r}) {
    ASSERT_NE(r, nullptr);
  }
  // Our map arrives (discovery works) ...
  const auto own = next<msg::Grid8>(own_r);
  ASSERT_TRUE(own.has_value()) << "our own map must stay on rt/map with the face off";
  // ... and after a further second, still no ROS 2 writer matched.
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(matched_writers(keep_r), 0);
  EXPECT_EQ(matched_writers(regions_r), 0);
  EXPECT_EQ(matched_writers(ros_map_r), 0);

  auto robot = make_dds_robot_port(comm, "amr_a");
  ASSERT_TRUE(robot.ok());
  MapCatcher robot_map;
  ASSERT_TRUE((*robot)->start(robot_map.handlers()).ok());
  EXPECT_TRUE(robot_map.wait());
}

TEST(Ros2SiteFaceDds, ARobotNamespacePlaceholderOnTheServerIsRefused) {
  auto comm = face_config(face_domain(1), true);
  comm.ros2.ros_namespace = "/{robot}";
  auto server = make_dds_server_port(comm, "amr_traffic_server");
  ASSERT_FALSE(server.ok());
  EXPECT_NE(server.error().message.find("comm.ros2.namespace"), std::string::npos)
      << server.error().message;
}

TEST(Ros2SiteFaceDds, ANamespaceHoldsTheTopicsAndAStateBeforeTheRegionsIsKept) {
  auto comm = face_config(face_domain(1), true);
  comm.ros2.ros_namespace = "/site_a/";
  comm.ros2.map_frame = "site_map";
  auto server = make_dds_server_port(comm, "amr_traffic_server");
  ASSERT_TRUE(server.ok()) << server.error().message;
  ASSERT_TRUE((*server)->start({}).ok());
  // The state before the regions (the other order than the server's): kept for them.
  std::vector<traffic::RegionStatus> states{{"gate", "amr_z", false, false, {}}};
  ASSERT_TRUE((*server)->publish_region_state(states, 1'000'000'000).ok());
  ASSERT_TRUE((*server)->publish_regions({site_regions(), 1, 2'000'000'000}).ok());
  ASSERT_TRUE((*server)->publish_map(site_map()).ok());
  ASSERT_TRUE((*server)->publish_prohibition_mask(site_keepout()).ok());
  RosTool rviz(comm);
  auto* info_r = rviz.reader<nav2_msgs::msg::dds_::CostmapFilterInfo_PubSubType>(
      "rt/site_a/keepout_filter_info");
  auto* map_r = rviz.reader<nav_msgs::msg::dds_::OccupancyGrid_PubSubType>("rt/site_a/map");
  auto* regions_r = rviz.reader<visualization_msgs::msg::dds_::MarkerArray_PubSubType>(
      "rt/site_a/traffic/regions");
  ASSERT_NE(info_r, nullptr);
  ASSERT_NE(map_r, nullptr);
  ASSERT_NE(regions_r, nullptr);
  const auto markers = next<MarkerArray>(regions_r);
  ASSERT_TRUE(markers.has_value());
  ASSERT_NE(find(*markers, kLabelsNs, 0), nullptr);
  EXPECT_EQ(find(*markers, kLabelsNs, 0)->text(), "gate: amr_z");
  EXPECT_EQ(find(*markers, kRegionsNs, 0)->header().frame_id(), "site_map");
  const auto info = next<FilterInfo>(info_r);
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->filter_mask_topic(), "/site_a/keepout_filter_mask");
  const auto map = next<OccupancyGrid>(map_r);
  ASSERT_TRUE(map.has_value());
  EXPECT_EQ(map->header().frame_id(), "site_map");
}

}  // namespace
}  // namespace amr::comm
