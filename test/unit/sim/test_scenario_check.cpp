#include "amr/sim/scenario_check.hpp"

#include <gtest/gtest.h>

#include "amr/core/cost_values.hpp"
#include "amr/costmap/map_io.hpp"
#include "amr/costmap/mask_render.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace amr::sim {
namespace {

namespace fs = std::filesystem;

/// A 10 m x 4 m room at 0.05 m; `wall` adds a full-height wall at x = 5 m.
class ScenarioCheckTest : public ::testing::Test {
 protected:
  void write_room(bool wall) {
    core::Grid<std::uint8_t> pixels({200, 80, 0.05, {0, 0, 0}}, 254);  // free
    for (int y = 0; y < 80; ++y) {
      for (int x = 0; x < 200; ++x) {
        const bool border = x < 2 || y < 2 || x >= 198 || y >= 78;
        const bool divider = wall && x >= 99 && x <= 101;
        if (border || divider) {
          pixels.at({x, y}) = 0;
        }
      }
    }
    costmap::MapMetadata m;
    m.image = "room.pgm";
    ASSERT_TRUE(costmap::write_map(dir_.path() / "room.yaml", m, pixels));
  }
  void write_one_way_lane() {
    core::Grid<std::uint16_t> lanes({200, 80, 0.05, {0, 0, 0}}, core::kNoLane);
    lanes.fill(costmap::lane_pixel_of(M_PI));  // the whole room is one-way towards -x
    costmap::MapMetadata m;
    m.image = "lanes.png";
    ASSERT_TRUE(costmap::write_lane_mask(dir_.path() / "lanes.yaml", m, lanes));
  }
  Scenario load(const std::string& body) {
    const auto file = dir_.write("s.yaml", "name: t\nworld: room.yaml\n" + body);
    return load_scenario(file);
  }
  std::vector<std::string> problems(const Scenario& s) {
    auto c = check_scenario(s);
    EXPECT_TRUE(c) << (c ? "" : c.error().message);
    return c ? c->problems : std::vector<std::string>{};
  }
  test_support::TempDir dir_;
};

TEST_F(ScenarioCheckTest, AReachableScenarioPasses) {
  write_room(false);
  const auto s = load(
      "robots:\n  - {id: a, start: [1, 2, 0], plan: [{goto: [9, 2, 0]}, {goto: [1, 2, 0]}]}\n");
  EXPECT_TRUE(problems(s).empty());
  const auto c = check_scenario(s);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->route_length_m[0], 16.0, 0.5);
  EXPECT_TRUE(validate_scenario(s));
}

TEST_F(ScenarioCheckTest, RejectsAGoalBehindAWall) {
  write_room(true);
  const auto s = load("robots:\n  - {id: a, start: [1, 2, 0], plan: [{goto: [9, 2, 0]}]}\n");
  const auto p = problems(s);
  ASSERT_EQ(p.size(), 1U);
  EXPECT_NE(p[0].find("robots[0] (a): plan[0] goto (9, 2): not reachable from (1, 2)"),
            std::string::npos)
      << p[0];
  const auto st = validate_scenario(s);
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("s.yaml"), std::string::npos);
}

TEST_F(ScenarioCheckTest, RejectsAStartInAWallOrWithoutClearance) {
  write_room(true);
  const auto s = load(
      "robots:\n  - {id: a, start: [5.0, 2, 0], plan: [{goto: [2, 2, 0]}]}\n"
      "  - {id: b, start: [8, 0.4, 0], plan: [{goto: [8, 2, 0]}]}\n");
  const auto p = problems(s);
  ASSERT_GE(p.size(), 2U);
  EXPECT_NE(p[0].find("robots[0] (a): start (5, 2): not in free space"), std::string::npos) << p[0];
  bool b_reported = false;
  for (const auto& line : p) {
    b_reported = b_reported || line.find("robots[1] (b): start (8, 0.4)") != std::string::npos;
  }
  EXPECT_TRUE(b_reported) << "0.4 m from the wall leaves 0.1 m beside a 0.3 m robot";
}

TEST_F(ScenarioCheckTest, ReachabilityFollowsTheLaneRules) {
  write_room(false);
  write_one_way_lane();
  const auto against = load(
      "lane_mask: lanes.yaml\n"
      "robots:\n  - {id: a, start: [1, 2, 0], plan: [{goto: [9, 2, 0]}]}\n");
  const auto p = problems(against);
  ASSERT_EQ(p.size(), 1U);
  EXPECT_NE(p[0].find("not reachable"), std::string::npos) << p[0];
  const auto with = load(
      "lane_mask: lanes.yaml\n"
      "robots:\n  - {id: a, start: [9, 2, 3.14159], plan: [{goto: [1, 2, 3.14159]}]}\n");
  EXPECT_TRUE(problems(with).empty());
}

TEST_F(ScenarioCheckTest, RejectsStartsInRegionsAndGoalsThatHoldThem) {
  write_room(false);
  const auto s = load(
      "regions:\n  - {id: mid, polygon: [[4, 0], [6, 0], [6, 4], [4, 4]], margin: 0.5}\n"
      "robots:\n  - {id: a, start: [3.7, 2, 0], plan: [{goto: [5, 2, 0]}, {goto: [9, 2, 0]}]}\n"
      "  - {id: b, start: [1, 2, 0], plan: [{goto: [9.1, 2, 0]}]}\n");
  const auto p = problems(s);
  ASSERT_EQ(p.size(), 3U);
  EXPECT_NE(p[0].find("start (3.7, 2): inside region mid"), std::string::npos) << p[0];
  EXPECT_NE(p[1].find("plan[0] goto (5, 2): inside region mid"), std::string::npos) << p[1];
  EXPECT_NE(p[2].find("robots[1] (b): final goal (9.1, 2): too close"), std::string::npos) << p[2];
}

TEST_F(ScenarioCheckTest, CountsThePassesOfEachRegionAndTheRouteInsideIt) {
  write_room(false);
  // mid spans x 4..6 with a 0.5 m margin: 3 m of a route along y = 2 per pass. a passes it
  // twice (there and back), b once; side, off every route, not at all.
  const auto s = load(
      "regions:\n  - {id: mid, polygon: [[4, 0], [6, 0], [6, 4], [4, 4]], margin: 0.5}\n"
      "  - {id: side, polygon: [[8, 3.5], [9, 3.5], [9, 3.9], [8, 3.9]], margin: 0}\n"
      "robots:\n  - {id: a, start: [1, 2, 0], plan: [{goto: [9, 2, 0]}, {goto: [1, 2, 0]}]}\n"
      "  - {id: b, start: [1, 1, 0], plan: [{goto: [9, 1, 0]}]}\n");
  const auto c = check_scenario(s);
  ASSERT_TRUE(c) << c.error().message;
  ASSERT_EQ(c->region_load.size(), 2U);
  EXPECT_EQ(c->region_load[0].region_id, "mid");
  EXPECT_EQ(c->region_load[0].passes, 3);
  EXPECT_NEAR(c->region_load[0].length_m, 9.0, 0.5);
  EXPECT_NEAR(region_turns_s(c->region_load[0]), 9.0 / 0.5 + 3 * 5.0, 1.0);
  EXPECT_EQ(c->region_load[1].passes, 0);
  EXPECT_DOUBLE_EQ(c->region_load[1].length_m, 0.0);
}

}  // namespace
}  // namespace amr::sim
