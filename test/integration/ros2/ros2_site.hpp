#pragma once
// The site both ROS 2 witnesses (Fast DDS and Cyclone DDS) look at: the gate room of
// write_gate_room() with a patch of unknown cells, a keep-out box and an upward lane authored
// with `amr mask`, a traffic.yaml and a robot.yaml with `comm.ros2.enabled`, and the two real
// processes. No DDS here: each witness brings its own implementation.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "amr/test_support/temp_dir.hpp"
#include "child_process.hpp"

namespace amr::ros2_site {

/// The PGM value of the room (200 x 60 cells at 5 cm, walls on the border cells) at `col`,
/// `row_from_top`: 0 wall, 254 free, 205 (unknown, as map_saver writes it) for the patch at
/// x in [9.3, 9.85), y in [2.45, 2.9).
int room_cell(int col, int row_from_top);

/// What a PGM value of the room reads as in nav_msgs/OccupancyGrid (map_server, trinary).
int occupancy_of(int pgm);

/// Every line a child printed so far, for failure messages.
std::string joined(const test::ChildProcess& p);

/// A test with the site in a temporary directory; domains `first_domain` .. + `domains` - 1.
class Site : public ::testing::Test {
 protected:
  Site(int first_domain, int domains) : first_domain_(first_domain), domains_(domains) {}
  void SetUp() override;

  std::unique_ptr<test::ChildProcess> start_server() const;
  /// amrd of amr_a on emulated wheel modules at (1, 1.5, 0), `lidar` "topic" or "none".
  std::unique_ptr<test::ChildProcess> start_amrd(const std::string& lidar) const;

  int domain_ = 0;
  test_support::TempDir dir_;

 private:
  int first_domain_;
  int domains_;
};

}  // namespace amr::ros2_site
