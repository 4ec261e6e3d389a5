// amr tune: a grid of DWA sets run through `amr sim` in lockstep and ranked best first.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "amr/config/dwa_config.hpp"
#include "amr/test_support/run_command.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace {

using nlohmann::json;

std::filesystem::path scenario(const std::string& name) {
  return amr::test_support::source_dir() / "config" / "scenarios" / (name + ".yaml");
}

json load_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  EXPECT_TRUE(in.good()) << file;
  json j;
  if (in.good()) {
    in >> j;
  }
  return j;
}

TEST(Tune, RanksTheSetsByTheirRunsAndWritesTheBestBack) {
  const amr::test_support::TempDir dir;
  const auto out = dir.path() / "tune";
  int status = 0;
  const std::string printed = amr::test_support::run_command(
      std::string(AMR_TOOL) + " tune --scenario " + scenario("prohibition_desk").string() +
          " --grid 'max_vel_x=0.25,0.5' --jobs 2 --json --out " + out.string() + " 2>/dev/null",
      status);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << printed;
  const json ranked = json::parse(printed);
  ASSERT_EQ(ranked.size(), 2U) << printed;
  EXPECT_EQ(load_json(out / "tune.json"), ranked);
  for (const auto& row : ranked) {
    EXPECT_TRUE(row.at("ran").get<bool>()) << row.dump();
    EXPECT_EQ(row.at("failures").get<int>(), 0) << row.dump();
    EXPECT_GT(row.at("path_length_m").get<double>(), 5.0) << row.dump();
    EXPECT_GT(row.at("min_clearance_m").get<double>(), 0.0) << row.dump();
  }
  // Same failures, so the earlier arrival wins: the faster robot.
  EXPECT_EQ(ranked[0].at("parameters"), "max_vel_x=0.5");
  EXPECT_LT(ranked[0].at("time_to_goal_s").get<double>(),
            ranked[1].at("time_to_goal_s").get<double>());

  // Each row is its own run's metrics: the 0.5 set is the shipped default, so a plain
  // lockstep `amr sim` of the scenario reproduces its time exactly.
  const auto plain = dir.path() / "plain";
  const std::string log = amr::test_support::run_command(
      std::string(AMR_TOOL) + " sim --scenario " + scenario("prohibition_desk").string() +
          " --out " + plain.string() + " --no-video --quiet 2>&1",
      status);
  ASSERT_EQ(status, 0) << log;
  const json metrics = load_json(plain / "metrics.json");
  EXPECT_DOUBLE_EQ(ranked[0].at("time_to_goal_s").get<double>(),
                   metrics.at("robots").at("amr_a").at("time_s").get<double>());
  const json set_metrics =
      load_json(std::filesystem::path(ranked[0].at("dir").get<std::string>()) / "metrics.json");
  EXPECT_EQ(set_metrics.at("robots"), metrics.at("robots"));

  // The set files and the best set load as DWA files with the grid's values.
  const auto slow = amr::config::load_dwa_file(
      std::filesystem::path(ranked[1].at("dir").get<std::string>()) / "dwa.yaml");
  EXPECT_DOUBLE_EQ(slow.max_vel_x, 0.25);
  const auto best = amr::config::load_dwa_file(out / "best_dwa.yaml");
  EXPECT_DOUBLE_EQ(best.max_vel_x, 0.5);
  EXPECT_DOUBLE_EQ(best.acc_lim_x, amr::config::DwaConfig{}.acc_lim_x);
}

TEST(Tune, ABadGridIsRefusedBeforeAnythingRuns) {
  const amr::test_support::TempDir dir;
  const auto out = dir.path() / "tune";
  for (const std::string& grid :
       {std::string("max_speed=1"), std::string("acc_lim_x=2,-1"), std::string("max_vel_x"),
        std::string("max_vel_x=0.3;max_vel_x=0.4"), std::string("vx_samples=10,")}) {
    int status = 0;
    const std::string log = amr::test_support::run_command(
        std::string(AMR_TOOL) + " tune --scenario " + scenario("prohibition_desk").string() +
            " --grid '" + grid + "' --out " + out.string() + " 2>&1",
        status);
    ASSERT_TRUE(WIFEXITED(status)) << grid;
    EXPECT_EQ(WEXITSTATUS(status), 2) << grid << ": " << log;
    EXPECT_NE(log.find("--grid"), std::string::npos) << grid << ": " << log;
    EXPECT_FALSE(std::filesystem::exists(out)) << grid << ": ran before checking every set";
  }
  int status = 0;
  const std::string log = amr::test_support::run_command(
      std::string(AMR_TOOL) + " tune --scenario " + scenario("prohibition_desk").string() +
          " --grid 'acc_lim_x=2,-1' --out " + out.string() + " 2>&1",
      status);
  EXPECT_NE(log.find("acc_lim_x"), std::string::npos) << log;
  EXPECT_NE(log.find("expected a number > 0"), std::string::npos) << log;
}

}  // namespace
