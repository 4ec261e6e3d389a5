#include "amr/costmap/map_io.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "amr/config/costmap_config.hpp"
#include "amr/costmap/costmap_builder.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace amr::costmap {
namespace {

using ::testing::HasSubstr;

/// A binary PGM (P5) from rows listed top to bottom, as an image file stores them.
std::string pgm(int w, int h, const std::vector<int>& top_down) {
  std::string s = "P5\n" + std::to_string(w) + " " + std::to_string(h) + "\n255\n";
  for (int v : top_down) {
    s.push_back(static_cast<char>(v));
  }
  return s;
}

std::string yaml(const std::string& image, const std::string& extra) {
  return "image: " + image +
         "\nresolution: 0.25\norigin: [-1.5, 2.25, 0.0]\noccupied_thresh: 0.65\n"
         "free_thresh: 0.196\n" +
         extra;
}

TEST(MapIo, TrinaryFollowsNav2ThresholdsAndFlipsRows) {
  test_support::TempDir dir;
  // Top row: black, white, 205 grey; bottom row: 100 (occ 0.608 -> unknown), 90 (occ 0.647
  // -> unknown, not > 0.65), 89 (occ 0.651 -> occupied).
  dir.write("m.pgm", pgm(3, 2, {0, 255, 205, 100, 90, 89}));
  const auto map = load_map(dir.write("m.yaml", yaml("m.pgm", "negate: 0\nmode: trinary\n")));
  ASSERT_TRUE(map.ok()) << map.error().message;
  const core::Grid<std::uint8_t>& c = map->costs;
  EXPECT_EQ(c.width(), 3);
  EXPECT_EQ(c.height(), 2);
  EXPECT_DOUBLE_EQ(c.geometry().resolution_m, 0.25);
  EXPECT_DOUBLE_EQ(c.geometry().origin.x, -1.5);
  EXPECT_DOUBLE_EQ(c.geometry().origin.y, 2.25);
  // Grid row 1 = top image row.
  EXPECT_EQ(c.at({0, 1}), core::kLethalCost);
  EXPECT_EQ(c.at({1, 1}), core::kFreeCost);
  EXPECT_EQ(c.at({2, 1}), core::kUnknownCost);
  EXPECT_EQ(c.at({0, 0}), core::kUnknownCost);
  EXPECT_EQ(c.at({1, 0}), core::kUnknownCost);
  EXPECT_EQ(c.at({2, 0}), core::kLethalCost);
  EXPECT_EQ(map->raw.at({2, 1}), 205);
  EXPECT_EQ(map->raw.at({2, 0}), 89);
  // World lookup at the non-trivial origin: cell (2, 0) spans x in [-1.0, -0.75).
  EXPECT_EQ(c.value_at({-0.8, 2.3}).value(), core::kLethalCost);
  EXPECT_FALSE(c.value_at({-1.6, 2.3}).has_value());
}

TEST(MapIo, NegateSwapsFreeAndOccupied) {
  test_support::TempDir dir;
  dir.write("m.pgm", pgm(2, 1, {0, 255}));
  const auto map = load_map(dir.write("m.yaml", yaml("m.pgm", "negate: 1\n")));
  ASSERT_TRUE(map.ok()) << map.error().message;
  EXPECT_EQ(map->costs.at({0, 0}), core::kFreeCost);
  EXPECT_EQ(map->costs.at({1, 0}), core::kLethalCost);
}

TEST(MapIo, ScaleModeGradesBetweenThresholds) {
  test_support::TempDir dir;
  // 128: occ = 1 - 128/255 = 0.498 -> rint((0.498 - 0.196) / (0.65 - 0.196) * 100) = 67
  //      -> StaticLayer: 67 / 100 * 254 = 170.18 -> 170.
  dir.write("m.pgm", pgm(3, 1, {128, 0, 255}));
  const auto map = load_map(dir.write("m.yaml", yaml("m.pgm", "negate: 0\nmode: scale\n")));
  ASSERT_TRUE(map.ok()) << map.error().message;
  const double occ = 1.0 - 128.0 / 255.0;
  const int p = static_cast<int>(std::rint((occ - 0.196) / (0.65 - 0.196) * 100.0));
  EXPECT_EQ(p, 67);
  EXPECT_EQ(map->costs.at({0, 0}), static_cast<std::uint8_t>(p / 100.0 * 254.0));
  EXPECT_EQ(map->costs.at({1, 0}), core::kLethalCost);
  EXPECT_EQ(map->costs.at({2, 0}), core::kFreeCost);
}

TEST(MapIo, RawModeTakesPixelAsOccupancy) {
  test_support::TempDir dir;
  dir.write("m.pgm", pgm(4, 1, {0, 50, 100, 101}));
  const auto map = load_map(dir.write("m.yaml", yaml("m.pgm", "negate: 0\nmode: raw\n")));
  ASSERT_TRUE(map.ok()) << map.error().message;
  EXPECT_EQ(map->costs.at({0, 0}), 0);
  EXPECT_EQ(map->costs.at({1, 0}), 127);  // 50 / 100 * 254
  EXPECT_EQ(map->costs.at({2, 0}), core::kLethalCost);
  EXPECT_EQ(map->costs.at({3, 0}), core::kUnknownCost);
}

TEST(MapIo, WriterRoundTripsMapAndLaneMask) {
  test_support::TempDir dir;
  core::GridGeometry g{5, 3, 0.1, {2.0, -1.0, 0.0}};
  core::Grid<std::uint8_t> pixels(g, 254);
  pixels.at({4, 0}) = 0;
  pixels.at({0, 2}) = 205;
  MapMetadata meta;
  meta.image = "w.png";
  meta.resolution_m = 0.1;
  meta.origin = g.origin;
  ASSERT_TRUE(write_map(dir.path() / "w.yaml", meta, pixels).ok());
  const auto back = load_map(dir.path() / "w.yaml");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_TRUE(back->costs.geometry().same_as(g));
  EXPECT_EQ(back->costs.at({4, 0}), core::kLethalCost);
  EXPECT_EQ(back->costs.at({0, 2}), core::kUnknownCost);
  EXPECT_EQ(back->costs.at({1, 1}), core::kFreeCost);
  EXPECT_EQ(back->raw.at({4, 0}), 0);

  core::Grid<std::uint16_t> lanes(g, core::kNoLane);
  lanes.at({1, 0}) = 9000;
  lanes.at({3, 2}) = 35999;
  meta.image = "l.png";
  ASSERT_TRUE(write_lane_mask(dir.path() / "l.yaml", meta, lanes).ok());
  const auto lane_back = load_lane_mask(dir.path() / "l.yaml");
  ASSERT_TRUE(lane_back.ok()) << lane_back.error().message;
  EXPECT_EQ(lane_back->at({1, 0}), 9000);
  EXPECT_EQ(lane_back->at({3, 2}), 35999);
  EXPECT_EQ(lane_back->at({0, 0}), core::kNoLane);
  EXPECT_TRUE(lane_back->geometry().same_as(g));
}

TEST(MapIoErrors, NameFileFieldAndExpectation) {
  test_support::TempDir dir;
  dir.write("m.pgm", pgm(1, 1, {0}));
  const auto no_res = load_map(dir.write("a.yaml", "image: m.pgm\norigin: [0,0,0]\n"));
  ASSERT_FALSE(no_res.ok());
  EXPECT_THAT(no_res.error().message, HasSubstr("a.yaml: resolution: expected a number > 0"));
  const auto bad_origin =
      load_map(dir.write("b.yaml",
                         "image: m.pgm\nresolution: 0.1\norigin: [0, 0]\nnegate: 0\n"
                         "occupied_thresh: 0.65\nfree_thresh: 0.2\n"));
  ASSERT_FALSE(bad_origin.ok());
  EXPECT_THAT(bad_origin.error().message, HasSubstr("origin: expected a list of 3 numbers"));
  const auto bad_mode = load_map(dir.write("c.yaml", yaml("m.pgm", "negate: 0\nmode: fancy\n")));
  ASSERT_FALSE(bad_mode.ok());
  EXPECT_THAT(bad_mode.error().message, HasSubstr("mode: expected one of trinary, scale, raw"));
  const auto missing = load_map(dir.write("d.yaml", yaml("nothere.pgm", "negate: 0\n")));
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(missing.error().message, HasSubstr("nothere.pgm"));
  const auto negate = load_map(dir.write("e.yaml", yaml("m.pgm", "negate: 7\n")));
  ASSERT_FALSE(negate.ok());
  EXPECT_THAT(negate.error().message, HasSubstr("negate: expected 0 or 1"));
  dir.write("junk.pgm", "this is not an image");
  const auto junk = load_map(dir.write("f.yaml", yaml("junk.pgm", "negate: 0\n")));
  ASSERT_FALSE(junk.ok());
  EXPECT_THAT(junk.error().message, HasSubstr("junk.pgm"));
  const auto no_file = load_map(dir.path() / "absent.yaml");
  ASSERT_FALSE(no_file.ok());
  EXPECT_THAT(no_file.error().message, HasSubstr("absent.yaml"));
}

TEST(MapIoErrors, LaneMaskMustBeSixteenBit) {
  test_support::TempDir dir;
  dir.write("m.pgm", pgm(2, 1, {0, 255}));
  const auto lanes = load_lane_mask(dir.write("l.yaml", yaml("m.pgm", "")));
  ASSERT_FALSE(lanes.ok());
  EXPECT_THAT(lanes.error().message, HasSubstr("expected a single-channel 16-bit PNG"));
}

TEST(MapIo, MasksFromImagesAtANonTrivialOriginAndResolutionLandOnTheirWorldCells) {
  test_support::TempDir dir;
  const core::GridGeometry g{40, 30, 0.25, {-1.5, 2.25, 0.0}};
  MapMetadata meta;
  meta.resolution_m = g.resolution_m;
  meta.origin = g.origin;
  core::Grid<std::uint8_t> keepout(g, 0);  // map_saver pixel values: 0 = occupied
  for (std::size_t i = 0; i < keepout.size(); ++i) {
    keepout[i] = 254;
  }
  for (int y = 5; y < 8; ++y) {
    for (int x = 10; x < 14; ++x) {
      keepout.at({x, y}) = 0;
    }
  }
  meta.image = "keepout.pgm";
  ASSERT_TRUE(write_map(dir.path() / "keepout.yaml", meta, keepout).ok());
  core::Grid<std::uint16_t> lanes(g, core::kNoLane);
  for (int y = 10; y < 12; ++y) {
    for (int x = 20; x < 25; ++x) {
      lanes.at({x, y}) = 9000;  // 90 deg: across a robot facing +x
    }
  }
  meta.image = "lanes.png";
  ASSERT_TRUE(write_lane_mask(dir.path() / "lanes.yaml", meta, lanes).ok());
  const auto mask = load_map(dir.path() / "keepout.yaml");
  ASSERT_TRUE(mask.ok()) << mask.error().message;
  const auto lane_mask = load_lane_mask(dir.path() / "lanes.yaml");
  ASSERT_TRUE(lane_mask.ok()) << lane_mask.error().message;

  // World centres of a few mask cells, and what the master must hold there.
  const auto world = [&](double cx, double cy) {
    return core::Vec2{g.origin.x + cx * g.resolution_m, g.origin.y + cy * g.resolution_m};
  };
  const std::vector<std::pair<core::Vec2, std::uint8_t>> expected{
      {world(10.5, 5.5), core::kLethalCost},
      {world(13.5, 7.5), core::kLethalCost},
      {world(9.5, 5.5), 0},
      {world(14.5, 7.5), 0},
      {world(20.5, 10.5), 128},
      {world(24.5, 11.5), 128},
      {world(25.5, 11.5), 0},
      {world(20.5, 12.5), 0}};
  config::CostmapConfig cfg;
  cfg.layers = {"prohibition", "lane"};
  cfg.local_width_m = 6.0;
  cfg.local_height_m = 5.0;
  // The map itself, a rolling window on its lattice, and a finer window (0.05 m) that samples
  // the masks by cell centre.
  for (const auto& [rolling, resolution] :
       {std::pair{false, 0.25}, std::pair{true, 0.25}, std::pair{true, 0.05}}) {
    cfg.local_resolution_m = resolution;
    auto built = build_costmap(cfg, g, rolling, "me");
    ASSERT_TRUE(built.layers.prohibition->set_mask(mask->costs, std::chrono::milliseconds(1)).ok());
    ASSERT_TRUE(built.layers.lane->set_lanes(*lane_mask, std::chrono::milliseconds(1)).ok());
    ASSERT_TRUE(
        built.costmap->set_robot_pose({2.5, 5.0, 0.0}, 0.3, std::chrono::milliseconds(1)).ok());
    built.costmap->update(std::chrono::milliseconds(2));
    const SnapshotHandle snap = built.costmap->acquire();
    for (const auto& [point, cost] : expected) {
      const auto value = snap->costs().value_at(point);
      ASSERT_TRUE(value.has_value()) << point.x << ", " << point.y;
      EXPECT_EQ(*value, cost) << "rolling " << rolling << " at " << resolution << " m: " << point.x
                              << ", " << point.y;
    }
  }
}

}  // namespace
}  // namespace amr::costmap
