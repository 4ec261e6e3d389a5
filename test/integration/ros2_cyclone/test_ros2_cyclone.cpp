// The ROS 2 face across DDS vendors: a Cyclone DDS participant (what a ROS 2 node on
// rmw_cyclonedds is on the wire) with its types compiled by Cyclone's idlc from the witness
// IDL, configured by config/ros2/cyclonedds_local.xml, reads the map, a filter mask and the
// region markers of a real amr-traffic-server and odom and /tf of a real amrd (emulated wheel
// modules, no lidar), and drives the robot with a goal_pose it writes. As root the test re-runs
// itself in a private network namespace. Domains 8-11.
#include <gtest/gtest.h>

#include <cmath>

#include "amr/test_support/netns.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "cyclone_witness.hpp"
#include "ros2_site.hpp"

namespace amr {
namespace {

using namespace std::chrono_literals;
using ros2_site::joined;

std::filesystem::path cyclone_config() {
  return test_support::source_dir() / "config" / "ros2" / "cyclonedds_local.xml";
}

int cell(const test::cyclone::GridSeen& g, double x, double y) {
  const auto cx = static_cast<int>(std::floor((x - g.origin_x) / g.resolution));
  const auto cy = static_cast<int>(std::floor((y - g.origin_y) / g.resolution));
  return g.data.at(static_cast<std::size_t>(cy) * g.width + static_cast<std::size_t>(cx));
}

class Ros2Cyclone : public ros2_site::Site {
 protected:
  Ros2Cyclone() : Site(8, 4) {}
};

TEST_F(Ros2Cyclone, ReadsTheSiteAndDrivesARobotFromAnotherDdsImplementation) {
  auto server = start_server();
  ASSERT_TRUE(server->wait_line("amr-traffic-server: domain", 15s, true)) << joined(*server);
  test::cyclone::Witness witness(domain_, cyclone_config().string());

  // The server's face, as rviz2 on rmw_cyclonedds would get it (late joiner: transient local).
  const auto map = witness.grid("rt/map", 15s);
  ASSERT_TRUE(map) << "no nav_msgs/OccupancyGrid on rt/map through Cyclone DDS\n"
                   << joined(*server);
  EXPECT_EQ(map->frame_id, "map");
  ASSERT_EQ(map->width, 200U);
  ASSERT_EQ(map->height, 60U);
  EXPECT_FLOAT_EQ(map->resolution, 0.05F);
  ASSERT_EQ(map->data.size(), 200U * 60U);
  int wrong = 0;
  for (int row = 0; row < 60; ++row) {  // OccupancyGrid rows count from the bottom
    for (int col = 0; col < 200; ++col) {
      const int want = ros2_site::occupancy_of(ros2_site::room_cell(col, 59 - row));
      wrong += map->data[static_cast<std::size_t>(row * 200 + col)] != want ? 1 : 0;
    }
  }
  EXPECT_EQ(wrong, 0) << "cells that are not map_server's 0 / 100 / -1 of the PGM";

  const auto keepout = witness.grid("rt/keepout_filter_mask", 10s);
  ASSERT_TRUE(keepout);
  EXPECT_EQ(cell(*keepout, 2.5, 2.5), 100) << "inside the keep-out box";
  EXPECT_EQ(cell(*keepout, 5.0, 1.5), 0) << "on the robot's line";

  const auto markers = witness.markers("rt/traffic/regions", 10s);
  ASSERT_TRUE(markers);
  ASSERT_FALSE(markers->actions.empty());
  EXPECT_EQ(markers->actions.front(), 3) << "DELETEALL first";
  EXPECT_GE(markers->line_strips, 1U);
  ASSERT_FALSE(markers->texts.empty());
  EXPECT_EQ(markers->texts.front(), "gate: free");

  // The robot's face, read and driven from Cyclone.
  auto amrd = start_amrd("none");
  ASSERT_TRUE(amrd->wait_line("amrd: ready", 40s, true)) << joined(*amrd);
  const auto start = witness.odom("rt/amr_a/odom", 10s);
  ASSERT_TRUE(start) << "no nav_msgs/Odometry on rt/amr_a/odom\n" << joined(*amrd);
  EXPECT_EQ(start->frame_id, "amr_a/odom");
  EXPECT_EQ(start->child_frame_id, "amr_a/base_link");
  const auto tf = witness.transforms(5s, {"amr_a/odom", "amr_a/base_link"});
  bool map_to_odom = false;
  bool odom_to_base = false;
  for (const auto& t : tf) {
    map_to_odom = map_to_odom || (t.parent == "map" && t.child == "amr_a/odom");
    odom_to_base = odom_to_base || (t.parent == "amr_a/odom" && t.child == "amr_a/base_link");
  }
  EXPECT_TRUE(map_to_odom) << tf.size() << " transforms seen";
  EXPECT_TRUE(odom_to_base) << tf.size() << " transforms seen";

  ASSERT_TRUE(witness.send_goal("rt/amr_a/goal_pose", "map", 4.0, 1.5, 0.0, 10s))
      << "amrd's goal_pose reader did not match the Cyclone writer\n"
      << joined(*amrd);
  ASSERT_TRUE(amrd->wait_line("amrd: goal", 10s, true)) << joined(*amrd);
  // Driving: the odometry moves east, toward the goal 3 m away.
  double moved = 0.0;
  const auto deadline = std::chrono::steady_clock::now() + 30s;
  while (moved < 1.5 && std::chrono::steady_clock::now() < deadline) {
    if (const auto o = witness.odom("rt/amr_a/odom", 1s)) {
      moved = o->x - start->x;
    }
  }
  EXPECT_GE(moved, 1.5) << "the robot did not drive toward the Cyclone goal\n" << joined(*amrd);
  EXPECT_EQ(amrd->signal_and_wait(SIGINT, 20s), 0) << joined(*amrd);
  EXPECT_EQ(server->signal_and_wait(SIGINT, 10s), 0) << joined(*server);
}

}  // namespace
}  // namespace amr

int main(int argc, char** argv) {
  if (const int rc = amr::test_support::rerun_in_private_netns(argc, argv); rc >= 0) {
    return rc;
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
