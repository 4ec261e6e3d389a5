// The shipped robot.yaml section builds a working filter.

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace amr::localization
