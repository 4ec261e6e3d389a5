#include "amr/config/robot_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "amr/config/config_error.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace amr::config {
namespace {

using test_support::TempDir;
using ::testing::HasSubstr;

std::string error_of(const std::filesystem::path& file) {
  try {
    (void)load_robot_config(file);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(RobotConfig, ShippedFileLoadsAndMatchesTheDefaults) {
  const RobotConfig shipped = load_robot_config(test_support::source_dir() / "config/robot.yaml");
  const RobotConfig defaults;
  EXPECT_EQ(shipped.can.interface, defaults.can.interface);
  EXPECT_EQ(shipped.can.left_node_id, 1);
  EXPECT_EQ(shipped.can.right_node_id, 2);
  EXPECT_DOUBLE_EQ(shipped.wheels.radius_m, defaults.wheels.radius_m);
  EXPECT_DOUBLE_EQ(shipped.control.rate_hz, 100.0);
  EXPECT_DOUBLE_EQ(shipped.control.cmd_timeout_s, 0.5);
  EXPECT_EQ(shipped.amcl.max_particles, defaults.amcl.max_particles);
  EXPECT_EQ(shipped.costmap.layers, defaults.costmap.layers);
  EXPECT_DOUBLE_EQ(shipped.costmap.lane.forward_cos, 0.4);
  EXPECT_EQ(shipped.costmap.lane.cost_against, 254);
  EXPECT_DOUBLE_EQ(shipped.costmap.fleet.fade_s, defaults.costmap.fleet.fade_s);
  EXPECT_EQ(shipped.costmap.rt_priority, defaults.costmap.rt_priority);
  EXPECT_DOUBLE_EQ(shipped.costmap.fleet.stale_timeout_s, defaults.costmap.fleet.stale_timeout_s);
  EXPECT_EQ(shipped.dwa.vx_samples, 20);
  EXPECT_DOUBLE_EQ(shipped.dwa.critics.path_distance_bias, 32.0);
  EXPECT_EQ(shipped.comm.transport, "local");
}

TEST(RobotConfig, TheShippedFileIsTheOneSourceOfDefaults) {
  // config/robot.yaml says its values are the defaults: every key must equal the compiled-in
  // value, or a scenario or robot without a file silently runs another configuration.
  const RobotConfig shipped = load_robot_config(test_support::source_dir() / "config/robot.yaml");
  const RobotConfig defaults;
  EXPECT_TRUE(shipped.can == defaults.can) << "can:";
  EXPECT_TRUE(shipped.wheels == defaults.wheels) << "wheels:";
  EXPECT_TRUE(shipped.control == defaults.control) << "control:";
  EXPECT_TRUE(shipped.amcl == defaults.amcl) << "amcl:";
  EXPECT_EQ(shipped.amcl.laser_model_type, defaults.amcl.laser_model_type);
  EXPECT_TRUE(shipped.costmap == defaults.costmap) << "costmap:";
  EXPECT_TRUE(shipped.dwa == defaults.dwa) << "dwa:";
  EXPECT_TRUE(shipped.planning == defaults.planning) << "planning:";
  EXPECT_TRUE(shipped.comm == defaults.comm) << "comm:";
  EXPECT_TRUE(shipped == defaults);
  // The comparison sees a changed default: it is not vacuous.
  RobotConfig changed = defaults;
  changed.planning.progress_checker.movement_time_allowance_s += 1.0;
  EXPECT_FALSE(changed == defaults);
}

TEST(RobotConfig, InflationWithoutAnythingToInflateIsAnError) {
  TempDir dir;
  const auto file = dir.write("robot.yaml", "costmap:\n  layers: [fleet, inflation, region]\n");
  EXPECT_THAT(error_of(file), HasSubstr("costmap.layers: expected 'static', 'obstacle' or "
                                        "'prohibition' with 'inflation'"));
  // Any order of the layers is fine: inflation grows the body obstacles wherever listed.
  const auto ok = dir.write("ok.yaml", "costmap:\n  layers: [inflation, prohibition, static]\n");
  EXPECT_EQ(error_of(ok), "");
}

TEST(RobotConfig, ProgressCheckerAndGoalDeadlineAreReadAndChecked) {
  TempDir dir;
  const auto config = load_robot_config(dir.write(
      "robot.yaml",
      "planning:\n  goal_timeout_s: 120\n  progress_checker: {required_movement_radius_m: 0.3, "
      "movement_time_allowance_s: 6}\n"));
  EXPECT_DOUBLE_EQ(config.planning.goal_timeout_s, 120.0);
  EXPECT_DOUBLE_EQ(config.planning.progress_checker.required_movement_radius_m, 0.3);
  EXPECT_DOUBLE_EQ(config.planning.progress_checker.movement_time_allowance_s, 6.0);
  const auto bad =
      dir.write("bad.yaml", "planning:\n  progress_checker: {movement_time_allowance_s: 0}\n");
  EXPECT_THAT(error_of(bad), HasSubstr("planning.progress_checker.movement_time_allowance_s"));
}

TEST(RobotConfig, EmptyFileGivesDefaults) {
  TempDir dir;
  const auto config = load_robot_config(dir.write("robot.yaml", ""));
  EXPECT_DOUBLE_EQ(config.dwa.max_vel_x, DwaConfig{}.max_vel_x);
}

TEST(RobotConfig, PartialOverrideKeepsOtherDefaults) {
  TempDir dir;
  const auto config = load_robot_config(
      dir.write("robot.yaml", "dwa:\n  max_vel_x: 0.8\ncan: {interface: vcan0}\n"));
  EXPECT_DOUBLE_EQ(config.dwa.max_vel_x, 0.8);
  EXPECT_EQ(config.can.interface, "vcan0");
  EXPECT_EQ(config.dwa.vth_samples, 20);
}

TEST(RobotConfig, WrongTypeMessageMatchesTheDocumentedFormat) {
  TempDir dir;
  const auto file = dir.write("config/robot.yaml", "dwa:\n  max_vel_x: fast\n");
  EXPECT_THAT(error_of(file), HasSubstr("robot.yaml: dwa.max_vel_x: expected a number >= 0, "
                                        "got \"fast\" (line 2)"));
}

TEST(RobotConfig, OutOfRange) {
  TempDir dir;
  EXPECT_THAT(error_of(dir.write("r.yaml", "control:\n  rate_hz: 5000\n")),
              HasSubstr("control.rate_hz: expected a number in [1, 1000], got 5000"));
}

TEST(RobotConfig, CrossFieldChecks) {
  TempDir dir;
  const auto message =
      error_of(dir.write("r.yaml",
                         "can: {left_node_id: 3, right_node_id: 3}\namcl: {min_particles: 5000}\n"
                         "costmap: {layers: [static, static]}\n"));
  EXPECT_THAT(message, HasSubstr("can.right_node_id: expected a node id different"));
  EXPECT_THAT(message, HasSubstr("amcl.min_particles: expected at most max_particles"));
  EXPECT_THAT(message, HasSubstr("costmap.layers: expected each layer at most once"));
}

TEST(RobotConfig, CostmapRealTimePriorityStaysBelowTheControlLoops) {
  TempDir dir;
  EXPECT_EQ(RobotConfig{}.costmap.rt_priority, 0) << "normal scheduling unless asked";
  const auto ok = load_robot_config(
      dir.write("ok.yaml", "control: {rt_priority: 80}\ncostmap: {rt_priority: 40}\n"));
  EXPECT_EQ(ok.costmap.rt_priority, 40);
  EXPECT_THAT(error_of(dir.write("eq.yaml",
                                 "control: {rt_priority: 40}\n"
                                 "costmap: {rt_priority: 40}\n")),
              HasSubstr("costmap.rt_priority: expected a priority below control.rt_priority "
                        "(40), got 40"));
  EXPECT_THAT(error_of(dir.write("range.yaml", "costmap: {rt_priority: 99}\n")),
              HasSubstr("costmap.rt_priority: expected an integer in [0, 98], got 99"));
}

TEST(RobotConfig, FleetFadeTimeIsReadAndChecked) {
  TempDir dir;
  const auto config = load_robot_config(
      dir.write("robot.yaml", "costmap:\n  fleet: {stale_timeout_s: 0.5, fade_s: 2.5}\n"));
  EXPECT_DOUBLE_EQ(config.costmap.fleet.stale_timeout_s, 0.5);
  EXPECT_DOUBLE_EQ(config.costmap.fleet.fade_s, 2.5);
  EXPECT_DOUBLE_EQ(load_robot_config(dir.write("zero.yaml", "costmap: {fleet: {fade_s: 0}}\n"))
                       .costmap.fleet.fade_s,
                   0.0);  // 0: a stale robot vanishes at the timeout
  EXPECT_THAT(error_of(dir.write("config/neg.yaml", "costmap:\n  fleet:\n    fade_s: -1\n")),
              HasSubstr("neg.yaml: costmap.fleet.fade_s: expected a number in [0, 60], got -1 "
                        "(line 3)"));
  EXPECT_THAT(error_of(dir.write("word.yaml", "costmap: {fleet: {fade_s: slowly}}\n")),
              HasSubstr("word.yaml: costmap.fleet.fade_s: expected a number in [0, 60], got "
                        "\"slowly\""));
  EXPECT_THAT(error_of(dir.write("typo.yaml", "costmap: {fleet: {fade: 1}}\n")),
              HasSubstr("costmap.fleet.fade: unknown key (did you mean 'fade_s'?)"));
}

TEST(RobotConfig, UnknownKeyAndUnknownSection) {
  TempDir dir;
  const auto message = error_of(dir.write("r.yaml", "dwa:\n  max_vel: 0.3\nplanner: {}\n"));
  EXPECT_THAT(message, HasSubstr("dwa.max_vel: unknown key (did you mean 'max_vel_x'?)"));
  EXPECT_THAT(message, HasSubstr("planner: unknown key"));
}

TEST(RobotConfig, AllProblemsAreReportedAtOnce) {
  TempDir dir;
  try {
    (void)load_robot_config(
        dir.write("r.yaml", "dwa: {max_vel_x: -1, vx_samples: 0}\nwheels: {radius_m: 0}\n"));
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.issues().size(), 3U);
  }
}

TEST(RobotConfig, NotYamlAtAll) {
  TempDir dir;
  EXPECT_THAT(error_of(dir.write("r.yaml", "dwa: [1, 2\n  : : {\n")),
              HasSubstr("r.yaml: not valid YAML"));
  EXPECT_THAT(error_of(dir.write("s.yaml", "- just\n- a list\n")),
              HasSubstr("expected a mapping (key: value) at the top level"));
}

TEST(RobotConfig, MissingFile) {
  TempDir dir;
  EXPECT_THAT(error_of(dir.path() / "absent.yaml"),
              HasSubstr("absent.yaml: cannot open file: No such file or directory"));
}

TEST(RobotConfig, TryLoadReturnsAnErrorInsteadOfThrowing) {
  TempDir dir;
  const auto result = try_load_robot_config(dir.write("r.yaml", "dwa: {sim_time: 0}\n"));
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().code, core::ErrorCode::parse_error);
  EXPECT_THAT(result.error().message, HasSubstr("dwa.sim_time"));
}

}  // namespace
}  // namespace amr::config
