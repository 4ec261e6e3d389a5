// The fleet suite end to end on a fixed subset: `amr suite` generates, runs (two processes at
// a time) and scores; suite.json must follow DESIGN.md "Fleet suite" with sane figures. Not
// all-pass yet (the navigation fixes of issue 15 land separately), but no collision and no
// region violation: those hold today.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "amr/test_support/run_command.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json read_json(const fs::path& file) {
  std::ifstream in(file);
  EXPECT_TRUE(in.good()) << file;
  json j;
  if (in.good()) {
    in >> j;
  }
  return j;
}

std::string suite_command(const fs::path& out, const fs::path& cache, const std::string& extra) {
  const auto src = amr::test_support::source_dir();
  return std::string(AMR_TOOL) + " suite --out " + out.string() + " --cache " + cache.string() +
         " --list " + (src / "test" / "integration" / "fleet_suite" / "subset.yaml").string() +
         " --robot-config " + (src / "config" / "robot.yaml").string() + " " + extra + " 2>&1";
}

TEST(FleetSuite, SubsetRunsAndReportsSaneFigures) {
  amr::test_support::TempDir dir;
  const fs::path out = dir.path() / "suite";
  int status = 0;
  const std::string log =
      amr::test_support::run_command(suite_command(out, dir.path() / "cache", "--jobs 2"), status);
  ASSERT_EQ(status, 0) << log;
  EXPECT_NE(log.find("summary: "), std::string::npos) << log;

  const json j = read_json(out / "suite.json");
  ASSERT_TRUE(j.contains("scenarios")) << j.dump(2);
  const auto& scenarios = j.at("scenarios");
  ASSERT_EQ(scenarios.size(), 3U);
  const std::set<std::string> expected{"junction_2r_s1", "corridor_2r_s1", "loop_2r_s1"};
  int completed = 0;
  for (const auto& s : scenarios) {
    const std::string name = s.at("name").get<std::string>();
    SCOPED_TRACE(name);
    EXPECT_EQ(expected.count(name), 1U);
    EXPECT_TRUE(s.at("ran").get<bool>()) << s.dump(2);
    EXPECT_EQ(s.at("robots").get<int>(), 2);
    EXPECT_EQ(s.at("seed").get<int>(), 1);
    EXPECT_EQ(name.rfind(s.at("layout").get<std::string>() + "_", 0), 0U);
    for (const char* key : {"completed", "deadlock"}) {
      EXPECT_TRUE(s.at(key).is_boolean()) << key;
    }
    for (const char* key : {"collisions", "region_violations", "abandoned", "stuck_episodes"}) {
      EXPECT_TRUE(s.at(key).is_number_integer()) << key;
      EXPECT_GE(s.at(key).get<int>(), 0) << key;
    }
    // Today's figures: nobody touches anything, nobody shares a region.
    EXPECT_EQ(s.at("collisions").get<int>(), 0) << s.dump(2);
    EXPECT_EQ(s.at("region_violations").get<int>(), 0) << s.dump(2);
    const double rmse = s.at("loc_rmse_mean_m").get<double>();
    const double rmse_max = s.at("loc_rmse_max_m").get<double>();
    EXPECT_GT(rmse, 0.0);
    EXPECT_LE(rmse, rmse_max);
    EXPECT_LT(rmse_max, 0.3) << "AMCL lost on a known map";
    EXPECT_GE(s.at("lane_violation_s").get<double>(), 0.0);
    EXPECT_LE(s.at("lane_violation_s").get<double>(), s.at("sim_time_s").get<double>() * 2);
    EXPECT_TRUE(s.at("time_ratio_mean").is_number() || s.at("time_ratio_mean").is_null());
    EXPECT_GT(s.at("wall_time_s").get<double>(), 0.0);
    // A completed scenario has nothing stuck at the end and no deadlock.
    if (s.at("completed").get<bool>()) {
      ++completed;
      EXPECT_FALSE(s.at("deadlock").get<bool>());
      EXPECT_EQ(s.at("stuck_unrecovered").get<int>(), 0);
      EXPECT_EQ(s.at("abandoned").get<int>(), 0);
      ASSERT_TRUE(s.at("time_ratio_mean").is_number()) << "finished in the fleet, so alone too";
      EXPECT_GE(s.at("time_ratio_mean").get<double>(), 0.8) << "faster in a fleet than alone?";
    }
    EXPECT_EQ(s.at("stuck_episodes").get<std::size_t>(), s.at("stuck").size());
    const fs::path dir_of = out / name;
    EXPECT_TRUE(fs::exists(dir_of / "metrics.json"));
    EXPECT_GT(fs::file_size(dir_of / "final.png"), 1000U);
    EXPECT_TRUE(fs::exists(dir_of / "scenario" / "scenario.yaml"));
  }
  const auto& sum = j.at("summary");
  EXPECT_EQ(sum.at("scenarios").get<int>(), 3);
  EXPECT_EQ(sum.at("completed").get<int>(), completed);
  EXPECT_EQ(sum.at("collisions").get<int>(), 0);
  EXPECT_EQ(sum.at("region_violations").get<int>(), 0);
  EXPECT_GT(fs::file_size(out / "mosaic.png"), 1000U);
  EXPECT_TRUE(fs::exists(out / "suite.txt"));

  // Lockstep is deterministic whatever the jobs: one scenario again, alone in its process,
  // gives the same metrics.json but for the wall time (single-robot times now from the cache).
  const fs::path again = dir.path() / "again";
  const std::string log2 = amr::test_support::run_command(
      suite_command(again, dir.path() / "cache", "--jobs 1 --filter '^junction_2r_s1$'"), status);
  ASSERT_EQ(status, 0) << log2;
  json a = read_json(out / "junction_2r_s1" / "metrics.json");
  json b = read_json(again / "junction_2r_s1" / "metrics.json");
  a.erase("wall_time_s");
  b.erase("wall_time_s");
  EXPECT_EQ(a, b);
  const json j2 = read_json(again / "suite.json");
  ASSERT_EQ(j2.at("scenarios").size(), 1U);
  for (const auto& s : scenarios) {
    if (s.at("name") == "junction_2r_s1") {
      EXPECT_EQ(j2.at("scenarios")[0].at("time_ratio_mean"), s.at("time_ratio_mean"));
    }
  }
  EXPECT_FALSE(fs::exists(again / "junction_2r_s1" / "alone")) << "single-robot runs cached";
}

}  // namespace
