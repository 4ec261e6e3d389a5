#include "amr/sim/fleet_suite.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <set>

#include "amr/config/config_error.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace amr::sim {
namespace {

Metrics fleet_run() {
  Metrics m;
  m.scenario = "corridor_3r_s4";
  m.completed = false;
  m.deadlock = true;
  m.sim_time_s = 200.0;
  m.wall_time_s = 12.5;
  m.collisions = 1;
  m.region_violations = 7;
  RobotMetrics a;
  a.reached = true;
  a.time_s = 30.0;
  a.loc_rmse_m = 0.02;
  a.lane_violation_s = 0.5;
  RobotMetrics b;
  b.reached = false;
  b.abandoned = 2;
  b.stuck_episodes = 1;
  b.loc_rmse_m = 0.06;
  b.lane_violation_s = 1.0;
  m.robots = {{"amr_1", a}, {"amr_2", b}};
  m.stuck.push_back({"amr_2", 20.0, 180.0, {4.5, 3.5}, "waiting_for_region corridor", false});
  m.waits.push_back({"region corridor", 150.0, {"amr_2"}});
  return m;
}

SuiteEntry entry() {
  SuiteEntry e;
  e.name = "corridor_3r_s4";
  e.layout = LayoutKind::corridor;
  e.robots = 2;
  e.seed = 4;
  return e;
}

TEST(FleetSuite, ScoresARunAgainstTheSingleRobotTimes) {
  const auto r = score_run(entry(), fleet_run(), {{"amr_1", 20.0}, {"amr_2", 50.0}});
  EXPECT_TRUE(r.ran);
  EXPECT_FALSE(r.completed);
  EXPECT_TRUE(r.deadlock);
  EXPECT_EQ(r.collisions, 1);
  EXPECT_EQ(r.region_violations, 7);
  EXPECT_EQ(r.abandoned, 2);
  EXPECT_EQ(r.stuck_episodes, 1);
  EXPECT_EQ(r.stuck_unrecovered, 1);
  EXPECT_NEAR(r.loc_rmse_mean_m, 0.04, 1e-12);
  EXPECT_NEAR(r.loc_rmse_max_m, 0.06, 1e-12);
  EXPECT_NEAR(r.lane_violation_s, 1.5, 1e-12);
  // amr_1: 30 / 20; amr_2 did not finish: the run's 200 s against its 50 s alone.
  ASSERT_TRUE(r.time_ratio_mean);
  EXPECT_NEAR(*r.time_ratio_mean, (1.5 + 4.0) / 2, 1e-12);
  // A robot that never finished alone is left out; none left: no ratio.
  EXPECT_NEAR(*score_run(entry(), fleet_run(), {{"amr_1", 20.0}}).time_ratio_mean, 1.5, 1e-12);
  EXPECT_FALSE(score_run(entry(), fleet_run(), {}).time_ratio_mean);
}

TEST(FleetSuite, SuiteJsonHasTheContractsShape) {
  SuiteResult not_run;
  not_run.entry = entry();
  not_run.entry.name = "broken";
  not_run.error = "generate: layout junction cannot have lanes";
  const std::vector<SuiteResult> results{
      score_run(entry(), fleet_run(), {{"amr_1", 20.0}, {"amr_2", 50.0}}), not_run};
  const auto j = nlohmann::ordered_json::parse(suite_json(results));
  ASSERT_TRUE(j.at("scenarios").is_array());
  ASSERT_EQ(j.at("scenarios").size(), 2U);
  const auto& s = j.at("scenarios")[0];
  // DESIGN.md "Fleet suite": these keys, in this order, with these types.
  const std::vector<std::string> keys{"name",
                                      "layout",
                                      "robots",
                                      "seed",
                                      "completed",
                                      "collisions",
                                      "region_violations",
                                      "deadlock",
                                      "abandoned",
                                      "stuck_episodes",
                                      "loc_rmse_mean_m",
                                      "loc_rmse_max_m",
                                      "lane_violation_s",
                                      "time_ratio_mean",
                                      "wall_time_s"};
  std::size_t i = 0;
  for (auto it = s.begin(); it != s.end() && i < keys.size(); ++it, ++i) {
    EXPECT_EQ(it.key(), keys[i]);
  }
  EXPECT_EQ(s.at("name"), "corridor_3r_s4");
  EXPECT_EQ(s.at("layout"), "corridor");
  EXPECT_TRUE(s.at("robots").is_number_integer());
  EXPECT_TRUE(s.at("seed").is_number_integer());
  EXPECT_TRUE(s.at("completed").is_boolean());
  EXPECT_EQ(s.at("region_violations"), 7);
  EXPECT_TRUE(s.at("deadlock").is_boolean());
  EXPECT_TRUE(s.at("time_ratio_mean").is_number());
  EXPECT_TRUE(s.at("wall_time_s").is_number());
  EXPECT_EQ(s.at("waits")[0].at("place"), "region corridor");
  EXPECT_EQ(s.at("stuck")[0].at("activity"), "waiting_for_region corridor");
  EXPECT_FALSE(s.at("stuck")[0].at("recovered").get<bool>());
  EXPECT_FALSE(j.at("scenarios")[1].at("ran").get<bool>());
  EXPECT_TRUE(j.at("scenarios")[1].at("time_ratio_mean").is_null());
  const auto& sum = j.at("summary");
  EXPECT_EQ(sum.at("scenarios"), 2);
  EXPECT_EQ(sum.at("completed"), 0);
  EXPECT_EQ(sum.at("collisions"), 1);
  EXPECT_EQ(sum.at("region_violations"), 7);
  EXPECT_EQ(sum.at("not_run"), 1);

  const auto table = suite_table(results);
  EXPECT_NE(table.find("corridor_3r_s4"), std::string::npos);
  EXPECT_NE(table.find("wait region corridor 150 s"), std::string::npos) << table;
  EXPECT_NE(table.find("not run: generate: layout junction"), std::string::npos) << table;
  EXPECT_NE(table.find("summary: 0/2 completed"), std::string::npos) << table;
}

TEST(FleetSuite, MetricsJsonRoundTrips) {
  const Metrics m = fleet_run();
  auto back = metrics_from_json(to_json(m));
  ASSERT_TRUE(back) << back.error().message;
  EXPECT_EQ(back->scenario, m.scenario);
  EXPECT_EQ(back->region_violations, 7);
  EXPECT_EQ(back->robots.at("amr_2").abandoned, 2U);
  EXPECT_EQ(back->robots.at("amr_2").stuck_episodes, 1);
  ASSERT_EQ(back->stuck.size(), 1U);
  EXPECT_EQ(back->stuck[0].where.x, 4.5);
  EXPECT_EQ(back->waits[0].place, "region corridor");
  auto broken = metrics_from_json("{\"scenario\": \"x\"}");
  ASSERT_FALSE(broken);
  EXPECT_NE(broken.error().message.find("completed"), std::string::npos) << broken.error().message;
}

TEST(FleetSuite, LoadsAListAndNamesEntriesByTheirOverrides) {
  test_support::TempDir dir;
  const auto file = dir.write("list.yaml",
                              "scenarios:\n"
                              "  - {layout: aisles, robots: 6, seed: 3}\n"
                              "  - {layout: corridor, robots: 3, seed: 4, wait_points: false}\n"
                              "  - {layout: loop, robots: 2, seed: 1, name: my_loop}\n");
  const auto list = load_suite_list(file);
  ASSERT_EQ(list.size(), 3U);
  EXPECT_EQ(list[0].name, "aisles_6r_s3");
  EXPECT_EQ(list[1].name, "corridor_3r_s4_nowp");
  EXPECT_EQ(list[1].features.wait_points, std::optional<bool>(false));
  EXPECT_EQ(list[2].name, "my_loop");
  EXPECT_EQ(list[2].layout, LayoutKind::loop);
}

TEST(FleetSuite, ABadListNamesTheFileAndEveryProblem) {
  test_support::TempDir dir;
  const auto file = dir.write("bad.yaml",
                              "scenarios:\n"
                              "  - {layout: maze, robots: 2, seed: 1}\n"
                              "  - {layout: loop, robots: 0, seed: 1, colour: red}\n"
                              "  - {layout: loop, robots: 2, seed: 1}\n"
                              "  - {layout: loop, robots: 2, seed: 1}\n");
  try {
    (void)load_suite_list(file);
    FAIL() << "expected a ConfigError";
  } catch (const config::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("scenarios[0].layout"), std::string::npos) << what;
    EXPECT_NE(what.find("scenarios[1].robots"), std::string::npos) << what;
    EXPECT_NE(what.find("scenarios[1].colour"), std::string::npos) << what;
    EXPECT_NE(what.find("loop_2r_s1 again"), std::string::npos) << what;
  }
}

TEST(FleetSuite, TheShippedSuiteCoversWhatItPromises) {
  const auto list =
      load_suite_list(test_support::source_dir() / "config" / "suite" / "fleet_suite.yaml");
  EXPECT_GE(list.size(), 40U);
  std::set<LayoutKind> layouts;
  std::set<int> robots;
  bool wait_points_on = false;
  bool wait_points_off = false;
  bool lanes_off = false;
  for (const auto& e : list) {
    layouts.insert(e.layout);
    robots.insert(e.robots);
    wait_points_on = wait_points_on || e.features.wait_points.value_or(false);
    wait_points_off =
        wait_points_off || (e.layout == LayoutKind::corridor && !e.features.wait_points);
    lanes_off = lanes_off || (e.layout == LayoutKind::loop && e.features.lanes == false);
  }
  EXPECT_EQ(layouts.size(), 5U);
  EXPECT_EQ(*robots.begin(), 2);
  EXPECT_EQ(*robots.rbegin(), 8);
  EXPECT_TRUE(wait_points_on && wait_points_off && lanes_off);
}

TEST(FleetSuite, MosaicWritesOneTilePerScenario) {
  test_support::TempDir dir;
  const auto out = dir.path() / "mosaic.png";
  ASSERT_TRUE(write_mosaic(
      {{"a", dir.path() / "missing.png", true}, {"b", dir.path() / "missing.png", false}}, out));
  EXPECT_GT(std::filesystem::file_size(out), 500U);
  EXPECT_FALSE(write_mosaic({}, out));
}

}  // namespace
}  // namespace amr::sim
