#include "amr/sim/scenario_generator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

#include "amr/sim/scenario_check.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace amr::sim {
namespace {

namespace fs = std::filesystem;

std::string bytes(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

GeneratorOptions options(LayoutKind layout, int robots, std::uint64_t seed, const fs::path& out) {
  GeneratorOptions o;
  o.layout = layout;
  o.robots = robots;
  o.seed = seed;
  o.out_dir = out;
  o.robot_config = test_support::source_dir() / "config" / "robot.yaml";
  return o;
}

TEST(ScenarioGenerator, TheSameOptionsGiveTheSameBytes) {
  test_support::TempDir dir;
  auto a = generate_scenario(options(LayoutKind::mixed, 6, 4, dir.path() / "a"));
  auto b = generate_scenario(options(LayoutKind::mixed, 6, 4, dir.path() / "b"));
  ASSERT_TRUE(a) << a.error().message;
  ASSERT_TRUE(b) << b.error().message;
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir.path() / "a")) {
    ++files;
    EXPECT_EQ(bytes(e.path()), bytes(dir.path() / "b" / e.path().filename()))
        << e.path().filename();
  }
  // scenario, map, keep-out and lane masks (YAML + image each), regions, robot.yaml
  EXPECT_EQ(files, 9U);
  auto c = generate_scenario(options(LayoutKind::mixed, 6, 5, dir.path() / "c"));
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_NE(bytes(dir.path() / "a" / "scenario.yaml"), bytes(dir.path() / "c" / "scenario.yaml"));
}

TEST(ScenarioGenerator, EveryLayoutHoldsTwoToEightRobotsAndPassesItsOwnChecks) {
  test_support::TempDir dir;
  for (LayoutKind k : {LayoutKind::aisles, LayoutKind::loop, LayoutKind::junction,
                       LayoutKind::corridor, LayoutKind::mixed}) {
    for (int n : {2, 8}) {
      const auto out = dir.path() / (std::string(to_string(k)) + std::to_string(n));
      auto g = generate_scenario(options(k, n, 3, out));
      ASSERT_TRUE(g) << to_string(k) << " " << n << ": " << g.error().message;
      EXPECT_EQ(g->scenario.robots.size(), static_cast<std::size_t>(n));
      EXPECT_TRUE(validate_scenario(g->scenario)) << to_string(k);
      EXPECT_EQ(g->scenario.robots.front().config, out / "robot.yaml");
      EXPECT_EQ(bytes(out / "robot.yaml"),
                bytes(test_support::source_dir() / "config" / "robot.yaml"));
      for (const auto& r : g->scenario.robots) {
        EXPECT_GE(r.plan.size(), 2U) << r.id;
        EXPECT_EQ(r.plan.back().goal, r.start) << r.id << ": returns home";
        for (const auto& reg : g->scenario.regions) {
          EXPECT_FALSE(reg.contains(r.start.position())) << r.id;
        }
      }
    }
  }
}

// Robots pass an exclusive region one at a time: with six robots crossing one corridor twice
// each, the region's passes end to end, not the longest route, set the time a run needs.
TEST(ScenarioGenerator, TheTimeLimitAllowsForTheBusiestRegionTakenInTurn) {
  test_support::TempDir dir;
  auto g = generate_scenario(options(LayoutKind::corridor, 6, 4, dir.path() / "c"));
  ASSERT_TRUE(g) << g.error().message;
  const auto c = check_scenario(g->scenario);
  ASSERT_TRUE(c) << c.error().message;
  double busiest = 0.0;
  double longest_route = 0.0;
  for (const auto& r : c->region_load) {
    busiest = std::max(busiest, region_turns_s(r));
  }
  for (const double l : c->route_length_m) {
    longest_route = std::max(longest_route, l);
  }
  ASSERT_GT(busiest, longest_route / 0.5 + 20.0) << "the corridor is the bottleneck here";
  EXPECT_GE(g->scenario.time_limit_s, 60.0 + 2.0 * busiest + 60.0);
}

TEST(ScenarioGenerator, FeaturesFollowTheOptions) {
  test_support::TempDir dir;
  auto loop = generate_scenario(options(LayoutKind::loop, 3, 1, dir.path() / "loop"));
  ASSERT_TRUE(loop) << loop.error().message;
  EXPECT_TRUE(loop->scenario.lane_mask.has_value());
  EXPECT_TRUE(loop->scenario.prohibition_mask.has_value());
  EXPECT_TRUE(loop->scenario.regions.empty());

  auto o = options(LayoutKind::loop, 3, 1, dir.path() / "plain");
  o.features.lanes = false;
  o.features.keep_out = false;
  auto plain = generate_scenario(o);
  ASSERT_TRUE(plain) << plain.error().message;
  EXPECT_FALSE(plain->scenario.lane_mask.has_value());
  EXPECT_FALSE(plain->scenario.prohibition_mask.has_value());

  auto c = options(LayoutKind::corridor, 3, 2, dir.path() / "corridor");
  c.features.wait_points = true;
  auto corridor = generate_scenario(c);
  ASSERT_TRUE(corridor) << corridor.error().message;
  ASSERT_EQ(corridor->scenario.regions.size(), 1U);
  EXPECT_EQ(corridor->scenario.regions[0].wait_points.size(), 4U);
  c.features.wait_points = false;
  c.out_dir = dir.path() / "corridor_nowp";
  auto bare = generate_scenario(c);
  ASSERT_TRUE(bare) << bare.error().message;
  EXPECT_TRUE(bare->scenario.regions[0].wait_points.empty());
}

TEST(ScenarioGenerator, RefusesWhatALayoutCannotHave) {
  test_support::TempDir dir;
  auto o = options(LayoutKind::junction, 4, 1, dir.path());
  o.features.lanes = true;
  auto g = generate_scenario(o);
  ASSERT_FALSE(g);
  EXPECT_NE(g.error().message.find("junction cannot have lanes"), std::string::npos)
      << g.error().message;

  auto many = generate_scenario(options(LayoutKind::junction, 9, 1, dir.path()));
  ASSERT_FALSE(many);
  EXPECT_NE(many.error().message.find("at most 8 robots"), std::string::npos)
      << many.error().message;

  auto no_config = options(LayoutKind::aisles, 2, 1, dir.path());
  no_config.robot_config = dir.path() / "missing.yaml";
  auto missing = generate_scenario(no_config);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("--robot-config"), std::string::npos);
}

TEST(ScenarioGenerator, KeepsAUsersSiteAndGeneratesOnlyRobots) {
  test_support::TempDir dir;
  // A user's site: the mixed layout's files, served by a traffic server config.
  auto site = generate_scenario(options(LayoutKind::mixed, 2, 1, dir.path() / "site"));
  ASSERT_TRUE(site) << site.error().message;
  const auto traffic = dir.write("site/traffic.yaml",
                                 "map: map.yaml\nprohibition_mask: keepout.yaml\n"
                                 "lane_mask: lanes.yaml\nregions: regions.yaml\n");
  auto o = options(LayoutKind::aisles, 5, 7, dir.path() / "mine");
  o.site = traffic;
  auto g = generate_scenario(o);
  ASSERT_TRUE(g) << g.error().message;
  EXPECT_EQ(g->scenario.robots.size(), 5U);
  EXPECT_EQ(fs::canonical(g->scenario.world), fs::canonical(dir.path() / "site" / "map.yaml"));
  EXPECT_EQ(fs::canonical(*g->scenario.lane_mask),
            fs::canonical(dir.path() / "site" / "lanes.yaml"));
  ASSERT_EQ(g->scenario.regions.size(), 1U);
  EXPECT_EQ(g->scenario.regions[0].id, "door");
  EXPECT_FALSE(fs::exists(dir.path() / "mine" / "map.pgm"))
      << "the site's map is kept, not redrawn";
  EXPECT_TRUE(validate_scenario(g->scenario));
}

TEST(ScenarioGenerator, SingleRobotCopyKeepsTheWorldAndOneRobot) {
  test_support::TempDir dir;
  auto g = generate_scenario(options(LayoutKind::corridor, 4, 1, dir.path() / "s"));
  ASSERT_TRUE(g) << g.error().message;
  const auto alone = dir.path() / "elsewhere" / "alone.yaml";
  fs::create_directories(alone.parent_path());
  ASSERT_TRUE(write_single_robot_scenario(g->file, "amr_3", alone));
  const auto s = load_scenario(alone);
  ASSERT_EQ(s.robots.size(), 1U);
  EXPECT_EQ(s.robots[0].id, "amr_3");
  EXPECT_EQ(s.robots[0].plan.size(), g->scenario.robots[2].plan.size());
  EXPECT_EQ(fs::canonical(s.world), fs::canonical(g->scenario.world));
  EXPECT_EQ(s.regions.size(), 1U);
  EXPECT_EQ(s.time_limit_s, g->scenario.time_limit_s);
  EXPECT_FALSE(write_single_robot_scenario(g->file, "nobody", alone));
}

}  // namespace
}  // namespace amr::sim
