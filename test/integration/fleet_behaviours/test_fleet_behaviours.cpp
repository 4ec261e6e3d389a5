// The fleet behaviours of issue 15, each in the smallest world that needs it
// (scenarios/two_halls.yaml: two halls joined by one aisle a single robot wide), through
// `amr sim` in lockstep and judged by metrics.json. Without the behaviour each scenario ends
// in a deadlock at its time limit, or with a goal given up or waited for.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "amr/test_support/run_command.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace {

using nlohmann::json;

class FleetBehaviours : public ::testing::Test {
 protected:
  json simulate(const std::string& scenario) {
    const auto file = amr::test_support::source_dir() / "test" / "integration" /
                      "fleet_behaviours" / "scenarios" / (scenario + ".yaml");
    const auto out = dir_.path() / scenario;
    int status = 0;
    const std::string log = amr::test_support::run_command(
        std::string(AMR_TOOL) + " sim --scenario " + file.string() + " --out " + out.string() +
            " --no-video --no-pictures --quiet 2>&1",
        status);
    EXPECT_EQ(status, 0) << log;
    std::ifstream in(out / "metrics.json");
    EXPECT_TRUE(in.good()) << "no metrics.json: " << log;
    json m;
    if (in.good()) {
      in >> m;
    }
    return m;
  }

  static void expect_everyone_arrived(const json& m) {
    ASSERT_TRUE(m.contains("robots")) << m.dump(2);
    EXPECT_TRUE(m.at("completed").get<bool>()) << m.dump(2);
    EXPECT_FALSE(m.at("deadlock").get<bool>()) << m.dump(2);
    EXPECT_EQ(m.at("collisions").get<int>(), 0) << m.dump(2);
    for (const auto& [id, r] : m.at("robots").items()) {
      EXPECT_TRUE(r.at("reached").get<bool>()) << id;
      EXPECT_EQ(r.at("abandoned").get<int>(), 0) << id << ": gave up a reachable goal";
    }
  }

  amr::test_support::TempDir dir_;
};

// amr_a parks in the middle of the only aisle when its mission is done. amr_b's live route is
// blocked by it, its static route is not: amr_b drives up to it, amr_a sees a robot come to a
// stop in front of it, makes way into the far hall (not past amr_b) and comes back.
TEST_F(FleetBehaviours, IdleRobotInAisleMakesWay) {
  const json m = simulate("idle_robot_in_aisle");
  expect_everyone_arrived(m);
  // amr_b sets off at 25 s; 12 m at up to 0.5 m/s plus the wait for amr_a to clear the aisle.
  EXPECT_LT(m.at("robots").at("amr_b").at("time_s").get<double>(), 150.0) << m.dump(2);
}

// Both robots in the aisle, nose to nose, no region: after standing a few seconds the one the
// rule picks (the larger id) backs out into a passing place with room to turn, waits until
// the other is by and its own live route is open again, then goes on.
TEST_F(FleetBehaviours, HeadOnInAisleOneBacksOut) {
  const json m = simulate("head_on_in_aisle");
  expect_everyone_arrived(m);
  for (const char* id : {"amr_a", "amr_b"}) {
    EXPECT_LT(m.at("robots").at(id).at("time_s").get<double>(), 150.0) << id << m.dump(2);
  }
}

// The first goal lies in a walled pocket: no route on the static map. It is given up at once
// with that reason (not waited for until a deadline), and the robot does its second step.
TEST_F(FleetBehaviours, UnreachableGoalFailsAtOnce) {
  const json m = simulate("unreachable_goal");
  ASSERT_TRUE(m.contains("robots")) << m.dump(2);
  const json& a = m.at("robots").at("amr_a");
  EXPECT_EQ(a.at("abandoned").get<int>(), 1) << m.dump(2);
  EXPECT_FALSE(m.at("deadlock").get<bool>()) << m.dump(2);
  // The second goal is 14 m away: driven, and the run over well before its 120 s limit.
  EXPECT_GT(a.at("path_length_m").get<double>(), 12.0) << m.dump(2);
  EXPECT_LT(m.at("sim_time_s").get<double>(), 60.0) << m.dump(2);
  EXPECT_EQ(m.at("collisions").get<int>(), 0);
}

}  // namespace
