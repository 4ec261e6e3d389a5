// The traffic server's ROS 2 face, its converters: values as map_server publishes them (from
// our own map loader), as Nav2's keep-out filter reads them, lane directions, rviz2 markers.
// Over Fast DDS: test_ros2_site_face_dds.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "amr/costmap/map_io.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "ros2_face_test_support.hpp"
#include "ros2_masks.hpp"
#include "ros2_region_markers.hpp"
#include "ros2_wire.hpp"

namespace amr::comm {
namespace {

using OccupancyGrid = nav_msgs::msg::dds_::OccupancyGrid_;
using testing::find;
using testing::Marker;
using testing::same_colour;
using testing::site_regions;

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

}  // namespace
}  // namespace amr::comm
