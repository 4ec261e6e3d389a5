#include "amr/sim/scenario.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "amr/config/config_error.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace amr::sim {
namespace {

using test_support::TempDir;
using ::testing::HasSubstr;

std::string error_of(const std::filesystem::path& file) {
  try {
    (void)load_scenario(file);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Scenario, ReadsTheDocumentedFormat) {
  TempDir dir;
  dir.write("maps/world.yaml", "image: world.pgm\n");
  dir.write("maps/keepout.yaml", "image: keepout.pgm\n");
  dir.write("robot.yaml", "");
  dir.write("regions.yaml", "- {id: narrow, polygon: [[4,0],[6,0],[6,2],[4,2]], margin: 0.5}\n");
  const auto file = dir.write("scenarios/narrow.yaml",
                              "name: narrow_path\n"
                              "world: ../maps/world.yaml\n"
                              "prohibition_mask: ../maps/keepout.yaml\n"
                              "regions: ../regions.yaml\n"
                              "layers: [static, inflation, region]\n"
                              "robot_defaults: { radius: 0.25, config: ../robot.yaml }\n"
                              "robots:\n"
                              "  - id: amr_a\n"
                              "    start: [1.0, 1.0, 0.0]\n"
                              "    priority: 1\n"
                              "    plan:\n"
                              "      - goto: [9.0, 1.0, 0.0]\n"
                              "      - dwell: 5.0\n"
                              "  - id: amr_b\n"
                              "    start: [9.0, 1.0, 3.14159]\n"
                              "    priority: 2\n"
                              "    radius: 0.3\n"
                              "time_limit_s: 120\n");
  const Scenario s = load_scenario(file);
  EXPECT_EQ(s.name, "narrow_path");
  EXPECT_EQ(std::filesystem::weakly_canonical(s.world),
            std::filesystem::weakly_canonical(dir.path() / "maps/world.yaml"));
  EXPECT_EQ(s.map, s.world);  // default: the world
  ASSERT_TRUE(s.prohibition_mask.has_value());
  EXPECT_FALSE(s.lane_mask.has_value());
  ASSERT_EQ(s.regions.size(), 1U);
  EXPECT_EQ(s.regions[0].id, "narrow");
  EXPECT_EQ(s.layers, (std::vector<std::string>{"static", "inflation", "region"}));
  ASSERT_EQ(s.robots.size(), 2U);
  EXPECT_EQ(s.robots[0].priority, 1);
  EXPECT_DOUBLE_EQ(s.robots[0].radius_m, 0.25);
  EXPECT_DOUBLE_EQ(s.robots[1].radius_m, 0.3);
  ASSERT_EQ(s.robots[0].plan.size(), 2U);
  EXPECT_EQ(s.robots[0].plan[0].kind, PlanStep::Kind::go_to);
  EXPECT_DOUBLE_EQ(s.robots[0].plan[0].goal.x, 9.0);
  EXPECT_EQ(s.robots[0].plan[1].kind, PlanStep::Kind::dwell);
  EXPECT_DOUBLE_EQ(s.robots[0].plan[1].dwell_s, 5.0);
  EXPECT_DOUBLE_EQ(s.time_limit_s, 120.0);
}

TEST(Scenario, InlineRegionsAndDefaultMargin) {
  TempDir dir;
  dir.write("w.yaml", "image: w.pgm\n");
  const auto s =
      load_scenario(dir.write("s.yaml",
                              "name: x\nworld: w.yaml\nrobot_defaults: {radius: 0.4}\n"
                              "regions:\n  - {id: cell, polygon: [[0,0],[2,0],[2,2],[0,2]]}\n"
                              "robots:\n  - {id: a, start: [0, 0, 0]}\n"));
  ASSERT_EQ(s.regions.size(), 1U);
  EXPECT_NEAR(s.regions[0].margin_m, 0.6, 1e-12);  // robot radius + 0.2 m
  EXPECT_EQ(s.layers.size(), 7U);                  // every layer by default
}

TEST(Scenario, EveryProblemIsNamed) {
  TempDir dir;
  const auto message =
      error_of(dir.write("s.yaml",
                         "name: bad\nworld: missing.yaml\nlayers: [static, teleport]\n"
                         "robots:\n"
                         "  - {id: a, start: [0, 0]}\n"
                         "  - {id: a, start: [1, 1, 0], plan: [{fly: 1}], speed: 3}\n"));
  EXPECT_THAT(message, HasSubstr("s.yaml: world: expected an existing file"));
  EXPECT_THAT(message, HasSubstr("layers: expected a list of strings, each one of"));
  EXPECT_THAT(message, HasSubstr("robots[0].start: expected a list of 3 numbers"));
  EXPECT_THAT(message, HasSubstr("robots[1].id: expected a unique robot id"));
  EXPECT_THAT(message, HasSubstr("robots[1].plan[0]: expected a step with"));
  EXPECT_THAT(message, HasSubstr("robots[1].speed: unknown key"));
}

TEST(Scenario, NoRobots) {
  TempDir dir;
  dir.write("w.yaml", "image: w.pgm\n");
  EXPECT_THAT(error_of(dir.write("s.yaml", "name: x\nworld: w.yaml\n")),
              HasSubstr("robots: expected a list of at least one robot"));
}

}  // namespace
}  // namespace amr::sim
