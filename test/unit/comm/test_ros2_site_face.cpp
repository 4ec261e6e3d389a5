// The traffic server's ROS 2 face: the converters' values (map_server's, Nav2's filters',
// rviz2's markers), and over real Fast DDS: plain DataReaders of the ROS 2 types, made with
// the eProsima API as a ROS 2 tool would, read what DdsServerPort writes with comm.ros2 on;
// with it off nothing of it exists.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

#include "amr/comm/dds_ports.hpp"
#include "amr/comm/participant.hpp"
#include "amr/comm/topics.hpp"
#include "amr/costmap/map_io.hpp"
#include "amr/msg/amr_msgsPubSubTypes.h"
#include "amr/msg/ros2_msgsPubSubTypes.h"
#include "amr/test_support/temp_dir.hpp"
#include "ros2_masks.hpp"
#include "ros2_region_markers.hpp"
#include "ros2_wire.hpp"

namespace amr::comm {
namespace {

using namespace std::chrono_literals;
namespace dds = eprosima::fastdds::dds;
using OccupancyGrid = nav_msgs::msg::dds_::OccupancyGrid_;
using FilterInfo = nav2_msgs::msg::dds_::CostmapFilterInfo_;
using MarkerArray = visualization_msgs::msg::dds_::MarkerArray_;
using Marker = visualization_msgs::msg::dds_::Marker_;

// ---------------------------------------------------------------- map_server values

/// A binary PGM (row 0 = top) and its map_server YAML; returns the YAML's path.
std::filesystem::path write_pgm_map(const test_support::TempDir& dir, const std::string& name,
                                    int width, int height, const std::vector<std::uint8_t>& pixels,
                                    const std::string& mode) {
  std::string pgm = "P5\n";
  pgm.append(std::to_string(width)).append(" ").append(std::to_string(height)).append("\n255\n");
  pgm.append(pixels.begin(), pixels.end());
  dir.write(name + ".pgm", pgm);
  std::string yaml = "image: ";
  yaml.append(name).append(".pgm\nresolution: 0.1\norigin: [1.5, -2.0, 0.3]\nnegate: 0\n");
  yaml.append("occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: ").append(mode).append("\n");
  return dir.write(name + ".yaml", yaml);
}

/// map_server's value of one grey pixel (nav2_map_server map_io.cpp, negate 0, no alpha).
int map_server_value(std::uint8_t grey, const std::string& mode) {
  const double occ = 1.0 - static_cast<double>(grey) / 255.0;
  if (mode == "raw") {
    return grey <= 100 ? grey : -1;
  }
  if (0.65 < occ) {
    return 100;
  }
  if (occ < 0.196) {
    return 0;
  }
  return mode == "trinary" ? -1 : static_cast<int>(std::rint((occ - 0.196) / (0.65 - 0.196) * 100));
}

/// The static map as the server publishes it: loaded as the server does, through the face.
OccupancyGrid published_map(const std::filesystem::path& yaml) {
  auto loaded = costmap::load_map(yaml);
  EXPECT_TRUE(loaded.ok()) << loaded.error().message;
  return to_occupancy_grid(loaded->costs, occupancy_translation(), "map", 1'500'000'000);
}

TEST(Ros2MapValues, TrinaryMapIsExactlyZeroHundredAndMinusOneWithTheYamlGeometry) {
  test_support::TempDir dir;
  // Top row: free, occupied, unknown (map_saver's 205), nearly black. Bottom: thresholds.
  const std::vector<std::uint8_t> pixels{254, 0, 205, 20, 255, 90, 205, 210};
  const auto m = published_map(write_pgm_map(dir, "trinary", 4, 2, pixels, "trinary"));
  EXPECT_EQ(m.header().frame_id(), "map");
  EXPECT_FLOAT_EQ(m.info().resolution(), 0.1F);
  EXPECT_EQ(m.info().width(), 4U);
  EXPECT_EQ(m.info().height(), 2U);
  EXPECT_DOUBLE_EQ(m.info().origin().position().x(), 1.5);
  EXPECT_DOUBLE_EQ(m.info().origin().position().y(), -2.0);
  EXPECT_NEAR(yaw_of(m.info().origin().orientation()), 0.3, 1e-12);
  EXPECT_EQ(m.header().stamp().sec(), 1);
  EXPECT_EQ(m.header().stamp().nanosec(), 500'000'000U);
  ASSERT_EQ(m.data().size(), 8U);
  std::set<int> seen;
  for (int row = 0; row < 2; ++row) {
    for (int col = 0; col < 4; ++col) {
      // OccupancyGrid row 0 is the image's bottom row (map_server).
      const auto got = m.data()[static_cast<std::size_t>((1 - row) * 4 + col)];
      EXPECT_EQ(got, map_server_value(pixels[static_cast<std::size_t>(row * 4 + col)], "trinary"))
          << "image row " << row << " col " << col;
      seen.insert(got);
    }
  }
  EXPECT_EQ(seen, (std::set<int>{-1, 0, 100}));
}

TEST(Ros2MapValues, ScaleAndRawModesGiveMapServersValuesForEveryGrey) {
  test_support::TempDir dir;
  std::vector<std::uint8_t> pixels(256);
  for (int v = 0; v < 256; ++v) {
    pixels[static_cast<std::size_t>(v)] = static_cast<std::uint8_t>(v);
  }
  for (const std::string mode : {"scale", "raw"}) {
    const auto m = published_map(write_pgm_map(dir, mode, 16, 16, pixels, mode));
    ASSERT_EQ(m.data().size(), 256U);
    int graded = 0;
    for (int row = 0; row < 16; ++row) {
      for (int col = 0; col < 16; ++col) {
        const int grey = row * 16 + col;
        const int want = map_server_value(static_cast<std::uint8_t>(grey), mode);
        EXPECT_EQ(m.data()[static_cast<std::size_t>((15 - row) * 16 + col)], want)
            << mode << " grey " << grey;
        graded += want > 0 && want < 100 ? 1 : 0;
      }
    }
    EXPECT_GT(graded, 50) << mode << ": the test must cover graded values";
  }
}

TEST(Ros2MapValues, OccupancyTranslationInvertsTheStaticLayersScaling) {
  const auto& t = occupancy_translation();
  for (int p = 0; p <= 100; ++p) {
    // costmap::load_map (costmap_2d StaticLayer): p / 100 * 254, truncated; 100 -> lethal.
    const auto cost = p == 100 ? 254 : static_cast<int>(static_cast<double>(p) / 100.0 * 254.0);
    EXPECT_EQ(t[static_cast<std::size_t>(cost)], p) << "cost " << cost;
  }
  EXPECT_EQ(t[255], -1);
  EXPECT_EQ(t[253], 100);
}

// ---------------------------------------------------------------- filters

TEST(Ros2FilterMasks, KeepoutMaskIsForbiddenHundredFreeZeroUnknownSkipped) {
  const auto& t = keepout_translation();
  EXPECT_EQ(t[0], 0);
  EXPECT_EQ(t[254], 100);
  EXPECT_EQ(t[253], 100);
  EXPECT_EQ(t[255], -1) << "KeepoutFilter skips -1 as ProhibitionLayer ignores unknown";
  EXPECT_EQ(t[127], 50);
  core::GridGeometry g;
  g.width = 3;
  g.height = 1;
  g.resolution_m = 0.05;
  core::Grid<std::uint8_t> mask(g);
  mask[0] = 254;
  mask[1] = 0;
  mask[2] = 255;
  const auto m = to_occupancy_grid(mask, keepout_translation(), "map", 0);
  ASSERT_EQ(m.data().size(), 3U);
  EXPECT_EQ(m.data()[0], 100);
  EXPECT_EQ(m.data()[1], 0);
  EXPECT_EQ(m.data()[2], -1);
}

TEST(Ros2FilterMasks, LaneCellsAreDirectionOver3Point6DegreesWrappedAndNoLaneUnknown) {
  EXPECT_EQ(lane_filter_value(0), 0);
  EXPECT_EQ(lane_filter_value(179), 0);
  EXPECT_EQ(lane_filter_value(180), 1) << "1.8 deg = half a step: rounds up";
  EXPECT_EQ(lane_filter_value(9000), 25);
  EXPECT_EQ(lane_filter_value(18000), 50);
  EXPECT_EQ(lane_filter_value(27000), 75);
  EXPECT_EQ(lane_filter_value(35819), 99);
  EXPECT_EQ(lane_filter_value(35820), 0) << "358.2 deg rounds to 100 steps = 360 deg = 0";
  EXPECT_EQ(lane_filter_value(35999), 0);
  EXPECT_EQ(lane_filter_value(65535), -1);
  EXPECT_EQ(lane_filter_value(36000), -1) << "no valid mask has it: no lane, no crash";
  for (int v = 0; v < 36000; ++v) {
    const auto cell = lane_filter_value(static_cast<std::uint16_t>(v));
    ASSERT_GE(cell, 0);
    ASSERT_LE(cell, 99);
    // base 0 + multiplier 3.6 * cell is within half a step of the direction (mod 360).
    const double diff = std::remainder(cell * 3.6 - v / 100.0, 360.0);
    ASSERT_LE(std::abs(diff), 1.8 + 1e-9) << v;
  }
  core::GridGeometry g;
  g.width = 2;
  g.height = 2;
  g.resolution_m = 0.25;
  g.origin = {-1.0, 2.0, -0.5};
  core::Grid<std::uint16_t> lanes(g, 65535);
  lanes[1] = 9000;
  lanes[2] = 35999;
  const auto m = to_lane_filter_mask(lanes, "site_map", 42);
  EXPECT_EQ(m.header().frame_id(), "site_map");
  EXPECT_FLOAT_EQ(m.info().resolution(), 0.25F);
  EXPECT_EQ(m.info().width(), 2U);
  EXPECT_EQ(m.info().height(), 2U);
  EXPECT_DOUBLE_EQ(m.info().origin().position().x(), -1.0);
  EXPECT_NEAR(yaw_of(m.info().origin().orientation()), -0.5, 1e-12);
  EXPECT_EQ(m.data(), (std::vector<std::int8_t>{-1, 25, 0, -1}));
}

TEST(Ros2FilterMasks, FilterInfoNamesTheMaskWithBaseAndMultiplier) {
  const auto info =
      filter_info(kLaneFilterType, "/lane_filter_mask", 0.0F, kLaneFilterMultiplierDeg, "map", 0);
  EXPECT_EQ(info.type(), 100);
  EXPECT_EQ(info.filter_mask_topic(), "/lane_filter_mask");
  EXPECT_FLOAT_EQ(info.base(), 0.0F);
  EXPECT_FLOAT_EQ(info.multiplier(), 3.6F);
  for (const int nav2_type : {0, 1, 2, 3}) {
    EXPECT_NE(kLaneFilterType, nav2_type) << "a Nav2 filter would take lanes for its own mask";
  }
}

// ---------------------------------------------------------------- markers

core::Region region(const std::string& id, std::vector<core::Vec2> points, double margin) {
  auto hull = core::ConvexPolygon::from_points(points);
  EXPECT_TRUE(hull.ok());
  return core::Region{id, *hull, margin, {}};
}

std::vector<core::Region> site_regions() {
  return {region("gate", {{0, 0}, {2, 0}, {2, 1}, {0, 1}}, 0.5),
          region("dock", {{5, 5}, {6, 5}, {6, 6}}, 0.0),
          region("cross", {{-2, -2}, {-1, -2}, {-1, -1}, {-2, -1}}, 0.3),
          region("lift", {{10, 0}, {11, 0}, {11, 1}, {10, 1}}, 0.3)};
}

const Marker* find(const MarkerArray& a, const std::string& ns, std::int32_t id) {
  for (const auto& m : a.markers()) {
    if (m.ns() == ns && m.id() == id) {
      return &m;
    }
  }
  return nullptr;
}

bool same_colour(const std_msgs::msg::dds_::ColorRGBA_& a,
                 const std_msgs::msg::dds_::ColorRGBA_& b) {
  return a.r() == b.r() && a.g() == b.g() && a.b() == b.b();
}

TEST(Ros2RegionMarkers, DeleteAllFirstThenOutlineMarginAndLabelPerRegion) {
  const auto regions = site_regions();
  const auto a = region_markers(regions, {}, "map");
  ASSERT_FALSE(a.markers().empty());
  EXPECT_EQ(a.markers()[0].action(), kMarkerDeleteAll);
  EXPECT_EQ(a.markers()[0].header().frame_id(), "map");
  // 4 outlines, 4 labels, 3 margins (dock has none).
  EXPECT_EQ(a.markers().size(), 1U + 4U + 4U + 3U);
  for (std::int32_t i = 0; i < 4; ++i) {
    const Marker* outline = find(a, kRegionsNs, i);
    ASSERT_NE(outline, nullptr) << i;
    EXPECT_EQ(outline->type(), kMarkerLineStrip);
    EXPECT_EQ(outline->action(), kMarkerAdd);
    EXPECT_EQ(outline->header().frame_id(), "map");
    EXPECT_DOUBLE_EQ(outline->scale().x(), 0.05);
    EXPECT_DOUBLE_EQ(outline->pose().orientation().w(), 1.0);
    const auto& hull = regions[static_cast<std::size_t>(i)].hull.vertices();
    ASSERT_EQ(outline->points().size(), hull.size() + 1);
    EXPECT_DOUBLE_EQ(outline->points().front().x(), outline->points().back().x()) << "closed";
    EXPECT_DOUBLE_EQ(outline->points().front().y(), outline->points().back().y()) << "closed";
    for (std::size_t k = 0; k < hull.size(); ++k) {
      EXPECT_DOUBLE_EQ(outline->points()[k].x(), hull[k].x);
      EXPECT_DOUBLE_EQ(outline->points()[k].y(), hull[k].y);
    }
    const Marker* label = find(a, kLabelsNs, i);
    ASSERT_NE(label, nullptr);
    EXPECT_EQ(label->type(), kMarkerTextViewFacing);
    EXPECT_GT(label->scale().z(), 0.0);
  }
  EXPECT_EQ(find(a, kMarginsNs, 1), nullptr) << "dock has no margin";
  const Marker* margin = find(a, kMarginsNs, 0);
  ASSERT_NE(margin, nullptr);
  EXPECT_LT(margin->scale().x(), 0.05);
  EXPECT_LT(margin->color().a(), 1.0F);
  EXPECT_DOUBLE_EQ(margin->points().front().x(), margin->points().back().x());
  for (const auto& p : margin->points()) {
    // The grown hull lies outside the region, within its margin (+ the arc approximation).
    const double d = regions[0].hull.signed_distance({p.x(), p.y()});
    EXPECT_GE(d, 0.5 - 1e-9);
    EXPECT_LE(d, 0.5 * 1.1);
  }
  const Marker* gate = find(a, kLabelsNs, 0);
  EXPECT_DOUBLE_EQ(gate->pose().position().x(), 1.0);
  EXPECT_DOUBLE_EQ(gate->pose().position().y(), 0.5);
  EXPECT_EQ(gate->text(), "gate: free");
}

TEST(Ros2RegionMarkers, ColourAndLabelFollowTheRegionState) {
  std::vector<traffic::RegionStatus> states(4);
  states[0] = {"gate", "amr_a", false, false, {"amr_b", "amr_c"}};
  states[1] = {"dock", "amr_d", true, false, {}};
  // Restored from the journal: unconfirmed and not (yet) alive.
  states[2] = {"cross", "amr_e", true, true, {}};
  states[3] = {"lift", "", false, false, {"amr_f"}};
  const auto a = region_markers(site_regions(), states, "map");
  const auto colour = [&](std::int32_t id) { return find(a, kRegionsNs, id)->color(); };
  EXPECT_TRUE(same_colour(colour(0), shade_colour(RegionShade::held)));
  EXPECT_TRUE(same_colour(colour(1), shade_colour(RegionShade::lost)));
  EXPECT_TRUE(same_colour(colour(2), shade_colour(RegionShade::unconfirmed)));
  EXPECT_TRUE(same_colour(colour(3), shade_colour(RegionShade::free)));
  EXPECT_TRUE(same_colour(find(a, kLabelsNs, 0)->color(), shade_colour(RegionShade::held)));
  EXPECT_TRUE(same_colour(find(a, kMarginsNs, 0)->color(), shade_colour(RegionShade::held)));
  EXPECT_EQ(find(a, kLabelsNs, 0)->text(), "gate: amr_a | queue: amr_b, amr_c");
  EXPECT_EQ(find(a, kLabelsNs, 1)->text(), "dock: amr_d");
  EXPECT_EQ(find(a, kLabelsNs, 3)->text(), "lift: free | queue: amr_f");

  const auto green = shade_colour(RegionShade::free);
  const auto orange = shade_colour(RegionShade::held);
  const auto red = shade_colour(RegionShade::lost);
  const auto yellow = shade_colour(RegionShade::unconfirmed);
  EXPECT_TRUE(green.g() > green.r() && green.g() > green.b());
  EXPECT_TRUE(orange.r() == 1.0F && orange.g() > 0.3F && orange.g() < 0.7F && orange.b() < 0.2F);
  EXPECT_TRUE(red.r() > 0.8F && red.g() < 0.2F && red.b() < 0.2F);
  EXPECT_TRUE(yellow.r() > 0.9F && yellow.g() > 0.8F && yellow.b() < 0.2F);
  for (const auto& c : {green, orange, red, yellow}) {
    EXPECT_EQ(c.a(), 1.0F);
  }
}

TEST(Ros2RegionMarkers, StatesOfUnknownRegionsAndOddInputAreHarmless) {
  const std::vector<traffic::RegionStatus> states{{"nowhere", "amr_a", false, false, {}}};
  const auto a = region_markers(site_regions(), states, "map");
  EXPECT_EQ(find(a, kLabelsNs, 0)->text(), "gate: free");
  const auto empty = region_markers({}, states, "map");
  ASSERT_EQ(empty.markers().size(), 1U) << "no regions: only the DELETEALL";
  EXPECT_EQ(empty.markers()[0].action(), kMarkerDeleteAll);
  EXPECT_DOUBLE_EQ(polygon_centroid({}).x, 0.0);
  const auto line = polygon_centroid({{0, 0}, {2, 0}, {4, 0}});
  EXPECT_DOUBLE_EQ(line.x, 2.0);
  auto nan_margin = site_regions();
  nan_margin[0].margin_m = std::nan("");
  EXPECT_EQ(find(region_markers(nan_margin, {}, "map"), kMarginsNs, 0), nullptr);
}

// ---------------------------------------------------------------- over Fast DDS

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
