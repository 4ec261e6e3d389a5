#include "ros2_site.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include "amr/test_support/gate_room.hpp"
#include "amr/test_support/run_command.hpp"

namespace amr::ros2_site {

int room_cell(int col, int row_from_top) {
  if (col == 0 || row_from_top == 0 || col == 199 || row_from_top == 59) {
    return 0;
  }
  if (col >= 186 && col < 197 && row_from_top >= 2 && row_from_top < 11) {
    return 205;
  }
  return 254;
}

int occupancy_of(int pgm) {
  return pgm == 0 ? 100 : (pgm == 205 ? -1 : 0);
}

std::string joined(const test::ChildProcess& p) {
  std::string out;
  for (const auto& l : p.lines()) {
    out.append(l).append("\n");
  }
  return out;
}

void Site::SetUp() {
  static int counter = 0;
  domain_ = first_domain_ + (static_cast<int>(::getpid()) * 3 + counter++) % domains_;
  test_support::write_gate_room(dir_);
  // The same room with a patch of unknown in the upper right corner, off every path, so -1
  // shows up in /map and the costmaps.
  std::string pgm = "P5\n200 60\n255\n";
  for (int row = 0; row < 60; ++row) {
    for (int col = 0; col < 200; ++col) {
      pgm.push_back(static_cast<char>(room_cell(col, row)));
    }
  }
  dir_.write("room.pgm", pgm);
  // A keep-out box in the upper left and an upward lane in the upper right, both off the
  // robot's line y = 1.5 (rendered by `amr mask`, as a site would author them).
  dir_.write("masks.yaml",
             "map: room.yaml\n"
             "prohibition:\n  - polygon: [[2.0, 2.2], [3.0, 2.2], [3.0, 2.8], [2.0, 2.8]]\n"
             "lanes:\n  - polygon: [[7.0, 2.2], [9.0, 2.2], [9.0, 2.8], [7.0, 2.8]]\n"
             "    direction_deg: 90\n");
  int st = -1;
  const std::string out = test_support::run_command(
      std::string(AMR_TOOL) + " mask --spec " + (dir_.path() / "masks.yaml").string() +
          " --prohibition " + (dir_.path() / "keepout.yaml").string() + " --lane " +
          (dir_.path() / "lanes.yaml").string() + " 2>&1",
      st);
  ASSERT_EQ(WEXITSTATUS(st), 0) << out;
  dir_.write("traffic.yaml", "comm: {domain_id: " + std::to_string(domain_) +
                                 ", ros2: {enabled: true}}\nmap: room.yaml\n"
                                 "prohibition_mask: keepout.yaml\nlane_mask: lanes.yaml\n"
                                 "regions: regions.yaml\ncontrol_socket: ctl.sock\n");
  dir_.write("robot.yaml",
             "comm: {ros2: {enabled: true}}\n"
             "control: {lock_memory: false, rate_hz: 50, tpdo_miss_limit: 25}\n"
             "costmap: {layers: [static, obstacle, inflation, region]}\n"
             "amcl: {min_particles: 100, max_particles: 300}\n");
}

std::unique_ptr<test::ChildProcess> Site::start_server() const {
  return std::make_unique<test::ChildProcess>(
      std::vector<std::string>{AMR_TRAFFIC_SERVER, "--config",
                               (dir_.path() / "traffic.yaml").string()},
      true);
}

std::unique_ptr<test::ChildProcess> Site::start_amrd(const std::string& lidar) const {
  return std::make_unique<test::ChildProcess>(
      std::vector<std::string>{AMR_AMRD, "--config", (dir_.path() / "robot.yaml").string(),
                               "--robot", "amr_a", "--can", "virtual", "--lidar", lidar, "--pose",
                               "1,1.5,0", "--domain", std::to_string(domain_), "--rt-priority",
                               "0"},
      true);
}

}  // namespace amr::ros2_site
