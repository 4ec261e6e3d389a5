#include "amr/costmap/mask_render.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "amr/costmap/map_io.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace amr::costmap {
namespace {

TEST(MaskRender, ShippedSpecRendersProhibitionAndLanesOverTheMap) {
  test_support::TempDir dir;
  const auto spec = test_support::source_dir() / "config/maps/test_corridor_masks.yaml";
  ASSERT_TRUE(render_mask_spec(spec, {dir.path() / "p.yaml", dir.path() / "l.yaml"}).ok());
  const auto map = load_map(test_support::source_dir() / "config/maps/test_corridor.yaml");
  const auto mask = load_map(dir.path() / "p.yaml");
  const auto lanes = load_lane_mask(dir.path() / "l.yaml");
  ASSERT_TRUE(map.ok() && mask.ok() && lanes.ok());
  EXPECT_TRUE(mask->costs.geometry().same_as(map->costs.geometry()));
  EXPECT_TRUE(lanes->geometry().same_as(map->costs.geometry()));
  EXPECT_EQ(mask->costs.value_at({1.5, 3.5}).value(), core::kLethalCost);  // in the zone
  EXPECT_EQ(mask->costs.value_at({3.5, 3.5}).value(), core::kFreeCost);
  EXPECT_EQ(lanes->value_at({5.0, 3.5}).value(), 0);      // polygon lane along +x
  EXPECT_EQ(lanes->value_at({5.0, 0.3}).value(), 18000);  // polyline drawn towards -x
  EXPECT_EQ(lanes->value_at({5.0, 2.0}).value(), core::kNoLane);
}

TEST(MaskRender, NonConvexPolygonUsesEvenOdd) {
  core::Grid<std::uint8_t> g(core::GridGeometry{10, 10, 1.0, {}}, 0);
  const std::vector<core::Vec2> u{{0, 0}, {10, 0}, {10, 10}, {7, 10},
                                  {7, 3}, {3, 3},  {3, 10},  {0, 10}};
  fill_polygon<std::uint8_t>(g, u, 1);
  EXPECT_EQ(g.at({1, 8}), 1);
  EXPECT_EQ(g.at({5, 8}), 0);  // the notch of the U
  EXPECT_EQ(g.at({5, 1}), 1);
  EXPECT_EQ(lane_pixel_of(-core::kPi / 2), 27000);
}

TEST(MaskRender, BadSpecNamesKey) {
  test_support::TempDir dir;
  const auto map = test_support::source_dir() / "config/maps/test_corridor.yaml";
  const auto spec =
      dir.write("s.yaml", "map: " + map.string() + "\nlanes:\n  - polyline: [[0, 0], [1, 0]]\n");
  const auto s = render_mask_spec(spec, {{}, dir.path() / "l.yaml"});
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.error().message, ::testing::HasSubstr("lanes[0].width: expected a number > 0"));
}

}  // namespace
}  // namespace amr::costmap
