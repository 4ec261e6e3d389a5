#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "amr/config/costmap_config.hpp"
#include "amr/core/angles.hpp"
#include "amr/costmap/costmap_builder.hpp"
#include "amr/costmap/map_io.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "test_helpers.hpp"

namespace amr::costmap {
namespace {

using testing::geometry;
using ::testing::HasSubstr;
using testing::master_at;
using testing::ms;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override {
    built_ = build_costmap(config::CostmapConfig{}, g_, false, "me");
    ASSERT_TRUE(built_.layers.static_layer->set_map(core::Grid<std::uint8_t>(g_, 0), ms(1)).ok());
    core::Grid<std::uint8_t> mask(g_, 0);
    mask.at({3, 3}) = core::kLethalCost;
    ASSERT_TRUE(built_.layers.prohibition->set_mask(mask, ms(1)).ok());
    core::Grid<std::uint16_t> lanes(g_, core::kNoLane);
    lanes.at({5, 5}) = 0;
    ASSERT_TRUE(built_.layers.lane->set_lanes(lanes, ms(1)).ok());
    const std::vector<core::Vec2> pts{{0.0, 0.0}, {0.3, 0.0}, {0.3, 0.3}};
    ASSERT_TRUE(
        built_.layers.region
            ->set_regions({{"r", core::ConvexPolygon::from_points(pts).value(), 0.2, {}}}, ms(1))
            .ok());
    ASSERT_TRUE(m().set_robot_pose({1.0, 1.0, core::kPi}, 0.3, ms(1)).ok());
    m().update(ms(1));
    ASSERT_EQ(master_at(m(), 3, 3), core::kLethalCost);
    ASSERT_EQ(master_at(m(), 5, 5), core::kLethalCost);  // against the lane
    ASSERT_EQ(master_at(m(), 1, 0), core::kLethalCost);  // region
  }
  LayeredCostmap& m() { return *built_.costmap; }
  void expect_previous_in_force() {
    m().update(ms(10));
    EXPECT_EQ(master_at(m(), 3, 3), core::kLethalCost);
    EXPECT_EQ(master_at(m(), 5, 5), core::kLethalCost);
    EXPECT_EQ(master_at(m(), 1, 0), core::kLethalCost);
  }
  core::GridGeometry g_ = geometry(20, 20, 0.1, {0.0, 0.0, 0.0});
  BuiltCostmap built_;
};

TEST_F(BadInput, MaskSizeOrResolutionMismatchingTheMap) {
  const auto wrong_size = built_.layers.prohibition->set_mask(
      core::Grid<std::uint8_t>(geometry(21, 20, 0.1), 0), ms(2));
  ASSERT_FALSE(wrong_size.ok());
  EXPECT_THAT(wrong_size.error().message, HasSubstr("prohibition mask: expected the map's"));
  EXPECT_THAT(wrong_size.error().message, HasSubstr("21 x 20"));
  const auto wrong_res = built_.layers.prohibition->set_mask(
      core::Grid<std::uint8_t>(geometry(20, 20, 0.05), 0), ms(2));
  ASSERT_FALSE(wrong_res.ok());
  const auto wrong_lane = built_.layers.lane->set_lanes(
      core::Grid<std::uint16_t>(geometry(20, 20, 0.1, {0.5, 0.0, 0.0}), 0), ms(2));
  ASSERT_FALSE(wrong_lane.ok());
  EXPECT_THAT(wrong_lane.error().message, HasSubstr("lane mask: expected the map's"));
  expect_previous_in_force();
}

TEST_F(BadInput, LaneValuesOutOfRange) {
  core::Grid<std::uint16_t> lanes(g_, core::kNoLane);
  lanes.at({2, 7}) = 36000;
  const auto s = built_.layers.lane->set_lanes(lanes, ms(2));
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.error().message, HasSubstr("cell (2, 7) = 36000, expected 0..35999"));
  // From a file: the image check names file, pixel and expectation.
  test_support::TempDir dir;
  MapMetadata meta;
  meta.image = "l.png";
  meta.resolution_m = 0.1;
  ASSERT_TRUE(write_lane_mask(dir.path() / "l.yaml", meta, lanes).ok());
  const auto loaded = load_lane_mask(dir.path() / "l.yaml");
  ASSERT_FALSE(loaded.ok());
  EXPECT_THAT(loaded.error().message, HasSubstr("l.png"));
  EXPECT_THAT(loaded.error().message, HasSubstr("36000, expected 0..35999 or 65535"));
  expect_previous_in_force();
}

TEST_F(BadInput, EightBitLaneImage) {
  test_support::TempDir dir;
  MapMetadata meta;
  meta.image = "l8.png";
  meta.resolution_m = 0.1;
  ASSERT_TRUE(write_map(dir.path() / "l8.yaml", meta, core::Grid<std::uint8_t>(g_, 7)).ok());
  const auto loaded = load_lane_mask(dir.path() / "l8.yaml");
  ASSERT_FALSE(loaded.ok());
  EXPECT_THAT(loaded.error().message, HasSubstr("expected a single-channel 16-bit PNG"));
  EXPECT_THAT(loaded.error().message, HasSubstr("got 8-bit"));
  expect_previous_in_force();
}

TEST_F(BadInput, DegenerateOrNonConvexRegions) {
  test_support::TempDir dir;
  const auto collinear = built_.layers.region->load_regions(
      dir.write("r.yaml", "- {id: line, polygon: [[0,0],[1,1],[2,2]]}\n"), 0.3, ms(2));
  ASSERT_FALSE(collinear.ok());
  EXPECT_THAT(collinear.error().message, HasSubstr("regions[0].polygon"));
  const auto two = built_.layers.region->load_regions(
      dir.write("r2.yaml", "- {id: two, polygon: [[0,0],[1,1],[0,0]]}\n"), 0.3, ms(2));
  ASSERT_FALSE(two.ok());
  const std::vector<core::Vec2> pts{{0.0, 0.0}, {1.0, 0.0}, {1.0, 1.0}};
  const auto hull = core::ConvexPolygon::from_points(pts).value();
  const auto dup =
      built_.layers.region->set_regions({{"a", hull, 0.2, {}}, {"a", hull, 0.2, {}}}, ms(2));
  ASSERT_FALSE(dup.ok());
  EXPECT_THAT(dup.error().message, HasSubstr("'a' appears twice"));
  const auto nan_margin = built_.layers.region->set_regions({{"a", hull, kNaN, {}}}, ms(2));
  ASSERT_FALSE(nan_margin.ok());
  EXPECT_THAT(nan_margin.error().message, HasSubstr("margin"));
  // A non-convex outline is taken as its convex hull (the paper's region), not rejected.
  const auto concave = built_.layers.region->load_regions(
      dir.write("r3.yaml", "- {id: c, polygon: [[0,0],[4,0],[4,4],[2,1],[0,4]]}\n"), 0.3, ms(2));
  EXPECT_TRUE(concave.ok()) << concave.error().message;
  m().update(ms(3));
  EXPECT_EQ(master_at(m(), 20 - 1, 15), core::kLethalCost);  // (1.95, 1.55) inside the hull
  EXPECT_EQ(master_at(m(), 3, 3), core::kLethalCost);
}

TEST_F(BadInput, NaNPoses) {
  const auto self = m().set_robot_pose({kNaN, 1.0, 0.0}, 0.3, ms(2));
  ASSERT_FALSE(self.ok());
  EXPECT_THAT(self.error().message, HasSubstr("robot pose: pose must be finite"));
  const auto fleet =
      built_.layers.fleet->set_robot_pose({RobotId::from("b"), {1.0, kNaN, 0.0}, 0.3, ms(2)});
  ASSERT_FALSE(fleet.ok());
  EXPECT_THAT(fleet.error().message, HasSubstr("b: fleet pose"));
  const auto radius =
      built_.layers.fleet->set_robot_pose({RobotId::from("b"), {1.0, 1.0, 0.0}, kNaN, ms(2)});
  ASSERT_FALSE(radius.ok());
  LaserScan scan;
  scan.sensor_pose = {0.0, 0.0, kNaN};
  ASSERT_FALSE(built_.layers.obstacle->set_scan(scan).ok());
  scan.sensor_pose = {};
  scan.ranges_m = {1.0F};
  const auto sizes = built_.layers.obstacle->set_scan(scan);
  ASSERT_FALSE(sizes.ok());
  EXPECT_THAT(sizes.error().message, HasSubstr("expected as many angles as ranges"));
  expect_previous_in_force();
  // The yaw in force is still the last good one (against the lane at (5, 5)).
  EXPECT_DOUBLE_EQ(built_.layers.lane->computed_yaw(), core::kPi);
}

}  // namespace
}  // namespace amr::costmap
