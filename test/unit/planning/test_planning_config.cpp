#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "amr/config/config_error.hpp"
#include "amr/config/dwa_config.hpp"
#include "amr/config/robot_config.hpp"
#include "amr/planning/global_planner.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace amr::planning {
namespace {

using test_support::source_dir;
using test_support::TempDir;

std::string error_of(const std::filesystem::path& file) {
  try {
    (void)config::load_robot_config(file);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return {};
}

TEST(PlanningConfig, ShippedDwaFileMatchesTheRobotYamlSection) {
  const config::RobotConfig robot =
      config::load_robot_config(source_dir() / "config" / "robot.yaml");
  const config::DwaConfig file = config::load_dwa_file(source_dir() / "config" / "dwa.yaml");
  // Same schema, same values: every field, byte for byte (DwaConfig is trivially copyable).
  EXPECT_EQ(std::memcmp(&robot.dwa, &file, sizeof(file)), 0);
  const config::DwaConfig defaults;
  EXPECT_EQ(std::memcmp(&defaults, &file, sizeof(file)), 0) << "dwa.yaml documents the defaults";
}

TEST(PlanningConfig, PlanningSectionDefaultsAndMapping) {
  const config::RobotConfig robot =
      config::load_robot_config(source_dir() / "config" / "robot.yaml");
  const config::PlannerConfig defaults;
  EXPECT_DOUBLE_EQ(robot.planning.neutral_cost, defaults.neutral_cost);
  EXPECT_EQ(robot.planning.lethal_cost, 253);
  EXPECT_EQ(robot.planning.region_policy, "stop");
  EXPECT_EQ(robot.planning.recovery.max_tries, defaults.recovery.max_tries);
  core::LaneRule rule;
  rule.cost_across = 100;
  config::PlannerConfig c = robot.planning;
  c.region_policy = "avoid";
  const GlobalPlannerParams p = GlobalPlannerParams::from_config(c, rule);
  EXPECT_EQ(p.region_policy, RegionPolicy::avoid);
  EXPECT_EQ(p.lane_rule.cost_across, 100);
  EXPECT_DOUBLE_EQ(p.cost_factor, c.cost_factor);
}

TEST(PlanningConfigFailures, BadValuesNameKeyExpectedAndGot) {
  TempDir dir;
  const std::string message = error_of(
      dir.write("r.yaml",
                "planning:\n  region_policy: wait\n  unknown_cost: 300\n  recovery: {max_tries: "
                "-1, spin: 2}\ndwa:\n  min_speed_theta: 2.0\n  forward_prune_distance: 0\n"));
  EXPECT_NE(message.find("planning.region_policy: expected"), std::string::npos) << message;
  EXPECT_NE(message.find("\"wait\""), std::string::npos) << message;
  EXPECT_NE(message.find("planning.unknown_cost: expected"), std::string::npos) << message;
  EXPECT_NE(message.find("planning.recovery.max_tries"), std::string::npos) << message;
  EXPECT_NE(message.find("planning.recovery.spin: unknown key"), std::string::npos) << message;
  EXPECT_NE(message.find("dwa.min_speed_theta: expected a number <= max_vel_theta"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("dwa.forward_prune_distance"), std::string::npos) << message;
}

}  // namespace
}  // namespace amr::planning
