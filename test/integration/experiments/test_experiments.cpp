// The paper's experiments end to end: `amr sim` on the scenario files in config/scenarios,
// judged by metrics.json (DESIGN.md "Contracts").
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "amr/test_support/netns.hpp"
#include "amr/test_support/run_command.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace {

using nlohmann::json;

std::string run(const std::string& command, int& status) {
  return amr::test_support::run_command(command, status);
}

class Experiments : public ::testing::Test {
 protected:
  /// Runs a scenario and returns its metrics.json.
  json simulate(const std::string& scenario, const std::string& extra = "") {
    const auto file =
        amr::test_support::source_dir() / "config" / "scenarios" / (scenario + ".yaml");
    out_ = dir_.path() / (scenario + std::to_string(runs_++));
    int status = 0;
    const std::string log =
        run(std::string(AMR_TOOL) + " sim --scenario " + file.string() + " --out " + out_.string() +
                " --no-video --quiet " + extra + " 2>&1",
            status);
    EXPECT_EQ(status, 0) << log;
    std::ifstream in(out_ / "metrics.json");
    EXPECT_TRUE(in.good()) << "no metrics.json: " << log;
    json m;
    if (in.good()) {
      in >> m;
    }
    return m;
  }

  static void expect_arrived_cleanly(const json& m) {
    EXPECT_TRUE(m.at("completed").get<bool>()) << m.dump(2);
    EXPECT_FALSE(m.at("deadlock").get<bool>()) << m.dump(2);
    EXPECT_EQ(m.at("collisions").get<int>(), 0) << m.dump(2);
    for (const auto& [id, r] : m.at("robots").items()) {
      EXPECT_TRUE(r.at("reached").get<bool>()) << id;
      EXPECT_LT(r.at("loc_rmse_m").get<double>(), 0.1) << id << ": AMCL error";
    }
  }

  void expect_pictures(const std::vector<std::string>& robots) const {
    EXPECT_GT(std::filesystem::file_size(out_ / "final.png"), 1000U);
    for (const auto& r : robots) {
      EXPECT_TRUE(std::filesystem::exists(out_ / ("costmap_" + r + "_5.png"))) << r;
    }
  }

  amr::test_support::TempDir dir_;
  std::filesystem::path out_;
  int runs_ = 0;
};

TEST_F(Experiments, ProhibitionDesk) {
  const json m = simulate("prohibition_desk");
  expect_arrived_cleanly(m);
  EXPECT_EQ(m.at("robots").at("amr_a").at("prohibited_s").get<double>(), 0.0) << m.dump(2);
  // It went round the desk, not straight through (start and goal are 9 m apart).
  EXPECT_GT(m.at("robots").at("amr_a").at("path_length_m").get<double>(), 9.2);
  expect_pictures({"amr_a"});
}

TEST_F(Experiments, ProhibitionDeskNoFilter) {
  // The problem the filter solves: with only the legs in its costmap the path runs under it.
  const json m = simulate("prohibition_desk_nofilter");
  EXPECT_GT(m.at("robots").at("amr_a").at("prohibited_s").get<double>(), 1.0) << m.dump(2);
  EXPECT_TRUE(m.at("robots").at("amr_a").at("reached").get<bool>());
}

TEST_F(Experiments, LaneBoxes) {
  const json m = simulate("lane_boxes");
  expect_arrived_cleanly(m);
  for (const auto* id : {"amr_a", "amr_b"}) {
    const auto& r = m.at("robots").at(id);
    EXPECT_EQ(r.at("lane_violation_s").get<double>(), 0.0) << id;
    // The straight line is 11 m; going round the boxes the lane's way is longer.
    EXPECT_GT(r.at("path_length_m").get<double>(), 12.0) << id;
  }
  expect_pictures({"amr_a", "amr_b"});
}

TEST_F(Experiments, FleetSwap) {
  const json m = simulate("fleet_swap");
  expect_arrived_cleanly(m);
  EXPECT_GE(m.at("min_separation_m").get<double>(), 0.1) << m.dump(2);
}

TEST_F(Experiments, FleetSwapLidarOnly) {
  // Reported beside fleet_swap (the demo's table); here only that it runs and says so.
  const json m = simulate("fleet_swap_lidar_only");
  ASSERT_TRUE(m.contains("min_separation_m"));
  EXPECT_TRUE(m.at("completed").get<bool>()) << m.dump(2);
  EXPECT_EQ(m.at("robots").size(), 2U);
}

TEST_F(Experiments, NarrowPath) {
  const json m = simulate("narrow_path");
  expect_arrived_cleanly(m);
  const auto& region = m.at("regions").at("narrow");
  EXPECT_EQ(region.at("max_occupancy").get<int>(), 1);
  EXPECT_EQ(region.at("entries"), json::array({"amr_b", "amr_a"})) << m.dump(2);
  // A waited while B, the higher priority, went through.
  EXPECT_GT(m.at("robots").at("amr_a").at("wait_s").get<double>(),
            m.at("robots").at("amr_b").at("wait_s").get<double>() + 10.0);
  expect_pictures({"amr_a", "amr_b"});
}

TEST_F(Experiments, ExclusiveArea) {
  const json m = simulate("exclusive_area");
  expect_arrived_cleanly(m);
  const auto& region = m.at("regions").at("work_area");
  EXPECT_EQ(region.at("max_occupancy").get<int>(), 1);
  EXPECT_EQ(region.at("entries"), json::array({"amr_b", "amr_a"})) << m.dump(2);
  EXPECT_GT(m.at("robots").at("amr_a").at("time_s").get<double>(),
            m.at("robots").at("amr_b").at("time_s").get<double>());
}

TEST_F(Experiments, LockstepIsDeterministic) {
  json a = simulate("narrow_path");
  json b = simulate("narrow_path");
  a.erase("wall_time_s");
  b.erase("wall_time_s");
  EXPECT_EQ(a, b);
}

TEST_F(Experiments, FleetSwapOverDds) {
  // Real Fast DDS participants (local profile) for the server and both robots.
  const json m = simulate("fleet_swap", "--comm dds --speed 1 --domain 91");
  expect_arrived_cleanly(m);
  EXPECT_GE(m.at("min_separation_m").get<double>(), 0.1) << m.dump(2);
}

TEST_F(Experiments, BadScenarioIsRejectedWithFileAndKey) {
  const auto file = dir_.path() / "bad.yaml";
  std::ofstream(file) << "name: bad\nworld: missing.yaml\nrobots:\n  - id: a\n    start: [0, 0]\n";
  int status = 0;
  const std::string log = run(std::string(AMR_TOOL) + " sim --scenario " + file.string() +
                                  " --out " + (dir_.path() / "o").string() + " 2>&1",
                              status);
  EXPECT_NE(status, 0);
  EXPECT_NE(log.find("bad.yaml"), std::string::npos) << log;
  EXPECT_NE(log.find("world"), std::string::npos) << log;
  EXPECT_NE(log.find("start"), std::string::npos) << log;
}

}  // namespace

int main(int argc, char** argv) {
  if (const int rc = amr::test_support::rerun_in_private_netns(argc, argv); rc >= 0) {
    return rc;
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
