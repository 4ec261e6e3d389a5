// The shipped robot.yaml section builds a working filter, equals the compiled-in defaults,
// and the localization keys reject bad values with a message naming the key.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "amr/config/config_error.hpp"

#include "amr/config/robot_config.hpp"
#include "amr/localization/amcl.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "sim_fixture.hpp"

namespace amr::localization {
namespace {

TEST(AmclFromYaml, TheShippedConfigBuildsAFilterThatTracks) {
  const config::RobotConfig robot =
      config::load_robot_config(test_support::source_dir() / "config" / "robot.yaml");
  const OccupancyGrid map = testing::make_test_map();
  Amcl amcl(robot.amcl, map, 1);
  const auto route = testing::make_route();
  ASSERT_TRUE(amcl.set_initial_pose(route.front(), Eigen::Matrix3d::Identity() * 0.01).ok());
  testing::Lidar lidar(map, 2);
  LaserScan scan = testing::make_scan_template();
  int updates = 0;
  std::size_t last = 0;
  for (std::size_t i = 0; i < 100; ++i) {
    lidar.measure(route[i], scan);
    if (amcl.update(route[i], scan).updated()) {
      ++updates;
      last = i;
    }
  }
  EXPECT_GE(updates, 15);
  EXPECT_LT(core::distance(amcl.estimate().pose.position(), route[last].position()), 0.05);
}

TEST(AmclFromYaml, TheShippedSectionEqualsTheCompiledInDefaults) {
  // One source of truth: a robot started without robot.yaml localizes as one started with it.
  const config::RobotConfig robot =
      config::load_robot_config(test_support::source_dir() / "config" / "robot.yaml");
  const config::AmclConfig defaults;
  EXPECT_EQ(robot.amcl.laser_model_type, defaults.laser_model_type);
  EXPECT_EQ(robot.amcl.alpha1, defaults.alpha1);
  EXPECT_EQ(robot.amcl.do_beamskip, defaults.do_beamskip);
  EXPECT_EQ(robot.amcl.health_max_std_xy, defaults.health_max_std_xy);
  EXPECT_TRUE(robot.amcl == defaults) << "config/robot.yaml amcl: differs from AmclConfig{}";
}

TEST(AmclFromYaml, NewKeysAreReadAndChecked) {
  test_support::TempDir dir;
  const auto ok = config::load_robot_config(
      dir.write("ok.yaml",
                "amcl: {do_beamskip: false, beam_skip_distance: 0.3, beam_skip_threshold: 0.4,\n"
                "       beam_skip_error_threshold: 0.8, fleet_exclusion_margin: 0.2,\n"
                "       health_max_std_xy: 0.3, health_max_std_yaw: 0.2,\n"
                "       health_min_explained_fraction: 0.6, health_explained_distance: 0.1,\n"
                "       health_min_cluster_weight: 0.7, health_clear_updates: 5}\n"));
  EXPECT_FALSE(ok.amcl.do_beamskip);
  EXPECT_DOUBLE_EQ(ok.amcl.beam_skip_distance, 0.3);
  EXPECT_DOUBLE_EQ(ok.amcl.beam_skip_threshold, 0.4);
  EXPECT_DOUBLE_EQ(ok.amcl.beam_skip_error_threshold, 0.8);
  EXPECT_DOUBLE_EQ(ok.amcl.fleet_exclusion_margin, 0.2);
  EXPECT_DOUBLE_EQ(ok.amcl.health_max_std_xy, 0.3);
  EXPECT_DOUBLE_EQ(ok.amcl.health_max_std_yaw, 0.2);
  EXPECT_DOUBLE_EQ(ok.amcl.health_min_explained_fraction, 0.6);
  EXPECT_DOUBLE_EQ(ok.amcl.health_explained_distance, 0.1);
  EXPECT_DOUBLE_EQ(ok.amcl.health_min_cluster_weight, 0.7);
  EXPECT_EQ(ok.amcl.health_clear_updates, 5);

  std::string message;
  try {
    (void)config::load_robot_config(
        dir.write("bad.yaml",
                  "amcl: {do_beamskip: maybe, beam_skip_threshold: 1.5,\n"
                  "       fleet_exclusion_margin: -0.1, health_clear_updates: 0}\n"));
  } catch (const config::ConfigError& e) {
    message = e.what();
  }
  EXPECT_THAT(message, ::testing::HasSubstr("bad.yaml"));
  EXPECT_THAT(message, ::testing::HasSubstr("amcl.do_beamskip: expected"));
  EXPECT_THAT(message,
              ::testing::HasSubstr("amcl.beam_skip_threshold: expected a number in [0, 1]"));
  EXPECT_THAT(message, ::testing::HasSubstr("amcl.fleet_exclusion_margin: expected a number >= 0"));
  EXPECT_THAT(message, ::testing::HasSubstr("amcl.health_clear_updates: expected"));
}

}  // namespace
}  // namespace amr::localization
