// The order of `costmap.layers` does not change what the planners see (fleet navigation
// issue): inflation grows the body obstacles wherever they are listed, and the lane filter
// stays out of the heading-free grid the DWA reads.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "amr/config/costmap_config.hpp"
#include "amr/costmap/costmap_builder.hpp"
#include "test_helpers.hpp"

namespace amr::costmap {
namespace {

using testing::geometry;
using testing::ms;

core::Grid<std::uint8_t> compose_with(const std::vector<std::string>& layers) {
  const auto g = geometry(60, 40, 0.05);
  config::CostmapConfig cfg;
  cfg.layers = layers;
  cfg.robot_radius_m = 0.35;
  auto built = build_costmap(cfg, g, false, "me");
  core::Grid<std::uint8_t> map(g, 0);
  map.at({5, 5}) = core::kLethalCost;
  core::Grid<std::uint8_t> keep_out(g, 0);
  for (int y = 15; y < 25; ++y) {
    for (int x = 25; x < 35; ++x) {
      keep_out.at({x, y}) = core::kLethalCost;
    }
  }
  EXPECT_TRUE(built.layers.static_layer->set_map(map, ms(1)).ok());
  EXPECT_TRUE(built.layers.prohibition->set_mask(keep_out, ms(1)).ok());
  EXPECT_TRUE(built.costmap->update(ms(2)));
  return built.costmap->acquire()->costs();
}

TEST(LayerOrder, AKeepOutListedAfterInflationIsInflatedLikeAWall) {
  // robot.yaml's own order put inflation before prohibition, and A* planned 0.15 m from a
  // keep-out with a 0.35 m body.
  const auto before = compose_with({"static", "obstacle", "inflation", "prohibition"});
  const auto after = compose_with({"static", "obstacle", "prohibition", "inflation"});
  for (std::size_t i = 0; i < before.size(); ++i) {
    ASSERT_EQ(before[i], after[i]) << "cell " << i;
  }
  // 0.15 m (3 cells) from the keep-out's edge: inscribed, not traversable for the body.
  EXPECT_EQ(before.at({22, 20}), core::kInscribedCost);
  EXPECT_GT(before.at({18, 20}), 0);  // the inflation ramp beyond the inscribed radius
}

TEST(LayerOrder, LaneCostsAreNotInflatedAndStayOutOfTheHeadingFreeGrid) {
  const auto g = geometry(60, 40, 0.05);
  config::CostmapConfig cfg;
  cfg.layers = {"static", "lane", "inflation"};
  auto built = build_costmap(cfg, g, false, "me");
  LayeredCostmap& m = *built.costmap;
  EXPECT_TRUE(m.has_heading_layer());
  ASSERT_TRUE(built.layers.static_layer->set_map(core::Grid<std::uint8_t>(g, 0), ms(1)).ok());
  core::Grid<std::uint16_t> lanes(g, core::kNoLane);
  for (int x = 0; x < 60; ++x) {
    lanes.at({x, 20}) = 18000;  // one row of lane pointing -x
  }
  ASSERT_TRUE(built.layers.lane->set_lanes(lanes, ms(1)).ok());
  ASSERT_TRUE(m.set_robot_pose({1.0, 0.5, 0.0}, 0.35, ms(1)).ok());  // facing +x: against
  ASSERT_TRUE(m.update(ms(2)));
  const SnapshotHandle s = m.acquire();
  // The master is exactly the paper's: against the lane for the current yaw is lethal...
  EXPECT_EQ(s->costs().at({30, 20}), core::kLethalCost);
  // ... but not inflated (the lane rule is for the centre, not a wall) ...
  EXPECT_EQ(s->costs().at({30, 21}), 0);
  // ... and the heading-free grid leaves the lane layer out entirely.
  EXPECT_EQ(s->heading_free_costs().at({30, 20}), 0);
  EXPECT_NE(&s->heading_free_costs(), &s->costs());
}

TEST(LayerOrder, WithoutALaneLayerTheHeadingFreeGridIsTheMaster) {
  const auto g = geometry(20, 20, 0.1);
  config::CostmapConfig cfg;
  cfg.layers = {"static", "inflation", "fleet"};
  auto built = build_costmap(cfg, g, false, "me");
  EXPECT_FALSE(built.costmap->has_heading_layer());
  ASSERT_TRUE(built.costmap->update(ms(1)));
  const SnapshotHandle s = built.costmap->acquire();
  EXPECT_EQ(&s->heading_free_costs(), &s->costs());
}

}  // namespace
}  // namespace amr::costmap
