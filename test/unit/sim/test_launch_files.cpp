// The files a multi-process run starts from: each is read back by the loader of the process
// that uses it, and must say what the scenario says.
#include "amr/sim/launch_files.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "amr/config/regions_config.hpp"
#include "amr/config/robot_config.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "amr/traffic/traffic_config.hpp"

namespace amr::sim {
namespace {

using test_support::TempDir;
using ::testing::HasSubstr;

Scenario shipped(const std::string& name) {
  return load_scenario(test_support::source_dir() / "config" / "scenarios" / (name + ".yaml"));
}

std::vector<std::string> lines_of(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) {
    lines.push_back(l);
  }
  return lines;
}

TEST(LaunchFiles, TheServerGetsTheScenariosWorldRegionsAndRobots) {
  const Scenario s = shipped("exclusive_area");
  TempDir dir;
  const auto launch = write_launch_files(
      s, {dir.path() / "launch", 141, {{"amr_a", "vcan0"}, {"amr_b", "vcan1"}}, {}});
  ASSERT_TRUE(launch) << launch.error().message;
  const traffic::TrafficConfig t = traffic::load_traffic_config(launch->traffic_config);
  EXPECT_EQ(t.comm.domain_id, 141);
  EXPECT_EQ(t.comm.transport, "local");
  EXPECT_EQ(std::filesystem::canonical(t.map), std::filesystem::canonical(s.map));
  EXPECT_EQ(t.robots, (std::vector<std::string>{"amr_a", "amr_b"}));
  EXPECT_DOUBLE_EQ(t.arbiter.contention_window_s, kScenarioContentionWindowS);
  EXPECT_TRUE(t.relay_on_pose);
  // The inline region, written out and read back as the server reads it.
  const auto regions = config::load_regions_file(t.regions, 0.5);
  ASSERT_EQ(regions.size(), s.regions.size());
  EXPECT_EQ(regions[0].id, "work_area");
  EXPECT_DOUBLE_EQ(regions[0].margin_m, s.regions[0].margin_m);
  EXPECT_EQ(regions[0].hull.vertices().size(), s.regions[0].hull.vertices().size());
  for (std::size_t i = 0; i < regions[0].hull.vertices().size(); ++i) {
    EXPECT_DOUBLE_EQ(regions[0].hull.vertices()[i].x, s.regions[0].hull.vertices()[i].x);
    EXPECT_DOUBLE_EQ(regions[0].hull.vertices()[i].y, s.regions[0].hull.vertices()[i].y);
  }
  ASSERT_EQ(regions[0].wait_points.size(), 2U);
  EXPECT_DOUBLE_EQ(regions[0].wait_points[1].x, 10.5);
}

TEST(LaunchFiles, EachRobotGetsItsConfigWithTheScenariosLayersRadiusInterfaceAndDomain) {
  const Scenario s = shipped("fleet_swap");
  TempDir dir;
  const auto launch = write_launch_files(
      s, {dir.path() / "launch", 142, {{"amr_a", "vcan1"}, {"amr_b", "can7"}}, {}});
  ASSERT_TRUE(launch) << launch.error().message;
  ASSERT_EQ(launch->robots.size(), 2U);
  const config::RobotConfig base = config::load_robot_config(s.robots[0].config);
  for (std::size_t i = 0; i < 2; ++i) {
    const RobotLaunch& r = launch->robots[i];
    EXPECT_EQ(r.id, s.robots[i].id);
    const config::RobotConfig c = config::load_robot_config(r.config);
    EXPECT_EQ(c.costmap.layers, s.layers);
    EXPECT_DOUBLE_EQ(c.costmap.robot_radius_m, s.robots[i].radius_m);
    EXPECT_EQ(c.can.interface, i == 0 ? "vcan1" : "can7");
    EXPECT_EQ(c.comm.domain_id, 142);
    // Everything else is the robot's own file.
    EXPECT_DOUBLE_EQ(c.control.max_vel_x, base.control.max_vel_x);
    EXPECT_EQ(c.amcl.max_particles, base.amcl.max_particles);
    EXPECT_DOUBLE_EQ(c.dwa.max_vel_x, base.dwa.max_vel_x);
  }
  const auto& argv = launch->robots[1].argv;
  const std::vector<std::string> expected{
      "amrd",    "--config",     launch->robots[1].config.string(),
      "--robot", "amr_b",        "--can",
      "can7",    "--lidar",      "topic",
      "--pose",  "10,3,3.14159", "--priority",
      "0"};
  EXPECT_EQ(argv, expected);
  const auto lines = lines_of(launch->commands);
  ASSERT_EQ(lines.size(), 3U);
  EXPECT_EQ(lines[0], "amr-traffic-server --config " + launch->traffic_config.string());
  EXPECT_THAT(lines[2], HasSubstr("amrd --config "));
  EXPECT_THAT(lines[2], HasSubstr("--robot amr_b --can can7 --lidar topic --pose 10,3,3.14159"));
}

TEST(LaunchFiles, AnOverlayChangesEveryRobotButNotWhatTheScenarioSays) {
  const Scenario s = shipped("fleet_swap");
  TempDir dir;
  const auto overlay = dir.write("overlay.yaml",
                                 "control: {rate_hz: 50, lock_memory: false}\n"
                                 "can: {interface: can9}\n"
                                 "costmap: {layers: [static], local_width_m: 6.0}\n");
  LaunchOptions o{dir.path() / "launch", 144, {{"amr_a", "vcan0"}, {"amr_b", "vcan1"}}, {}};
  o.robot_overlay = overlay;
  const auto launch = write_launch_files(s, o);
  ASSERT_TRUE(launch) << launch.error().message;
  const config::RobotConfig base = config::load_robot_config(s.robots[0].config);
  const config::RobotConfig c = config::load_robot_config(launch->robots[0].config);
  EXPECT_DOUBLE_EQ(c.control.rate_hz, 50.0);
  EXPECT_FALSE(c.control.lock_memory);
  EXPECT_DOUBLE_EQ(c.control.max_vel_x, base.control.max_vel_x);  // the rest of control: stays
  EXPECT_DOUBLE_EQ(c.costmap.local_width_m, 6.0);
  EXPECT_EQ(c.costmap.layers, s.layers);
  EXPECT_EQ(c.can.interface, "vcan0");

  o.robot_overlay = dir.write("bad.yaml", "- not a map\n");
  const auto bad = write_launch_files(s, o);
  ASSERT_FALSE(bad);
  EXPECT_THAT(bad.error().message, HasSubstr("bad.yaml: expected a map"));
  o.robot_overlay = dir.write("unknown.yaml", "control: {rate_hertz: 50}\n");
  const auto unknown = write_launch_files(s, o);
  ASSERT_FALSE(unknown);
  EXPECT_THAT(unknown.error().message, HasSubstr("rate_hertz"));
  // The world and server written here have no ROS 2 face: a robot with it would never start.
  o.robot_overlay = dir.write("ros2.yaml", "comm: {ros2: {enabled: true}}\n");
  const auto ros2 = write_launch_files(s, o);
  ASSERT_FALSE(ros2);
  EXPECT_THAT(ros2.error().message, HasSubstr("ros2.yaml: comm.ros2.enabled: the world-only"));
}

TEST(LaunchFiles, AMissingInterfaceIsAnError) {
  const Scenario s = shipped("fleet_swap");
  TempDir dir;
  const auto launch = write_launch_files(s, {dir.path() / "launch", 143, {{"amr_a", "vcan0"}}, {}});
  ASSERT_FALSE(launch);
  EXPECT_THAT(launch.error().message, HasSubstr("amr_b"));
}

TEST(LaunchFiles, CanMapDefaultsToOneVcanPerRobotAndNamesBadEntries) {
  const Scenario s = shipped("fleet_swap");
  const auto defaults = parse_can_map("", s);
  ASSERT_TRUE(defaults);
  EXPECT_EQ(defaults->at("amr_a"), "vcan0");
  EXPECT_EQ(defaults->at("amr_b"), "vcan1");
  const auto given = parse_can_map("amr_b=can0,amr_a=can1", s);
  ASSERT_TRUE(given);
  EXPECT_EQ(given->at("amr_a"), "can1");
  const auto error = [&](const std::string& text) {
    const auto r = parse_can_map(text, s);
    return r ? std::string() : r.error().message;
  };
  EXPECT_THAT(error("amr_a=vcan0"), HasSubstr("no interface for robot \"amr_b\""));
  EXPECT_THAT(error("amr_a=vcan0,amr_a=vcan1,amr_b=vcan2"), HasSubstr("given twice"));
  EXPECT_THAT(error("amr_a=vcan0,amr_c=vcan1"), HasSubstr("\"amr_c\" is not a robot"));
  EXPECT_THAT(error("amr_a:vcan0"), HasSubstr("expected ROBOT=INTERFACE"));
  EXPECT_THAT(error("amr_a=,amr_b=vcan1"), HasSubstr("expected ROBOT=INTERFACE"));
}

}  // namespace
}  // namespace amr::sim
