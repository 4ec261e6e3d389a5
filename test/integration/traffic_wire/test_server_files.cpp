// The real amr-traffic-server process serving real map_server files (the repository's map,
// masks rendered by `amr mask`, a 2000 x 2000 16-bit lane mask written by map_io) to a robot
// process over real Fast DDS: what arrives is bit-exact what map_io reads from the files, live
// reloads republish, and a bad file is rejected while the previous version stays published.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "amr/costmap/map_io.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "amr/traffic/control_channel.hpp"
#include "child_process.hpp"
#include "netns_main.hpp"

namespace amr {
namespace {

using namespace std::chrono_literals;
using test::ChildProcess;
namespace fs = std::filesystem;

/// Same digest as robot_process prints: FNV-1a over every cell value, row-major.
template <class T>
std::string describe(const char* what, std::uint32_t version, const core::Grid<T>& g) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const T v : g.cells()) {
    h = (h ^ static_cast<std::uint64_t>(v)) * 1099511628211ULL;
  }
  return std::string("grid ") + what + " " + std::to_string(version) + " " +
         std::to_string(g.width()) + "x" + std::to_string(g.height()) + " " + std::to_string(h);
}

std::vector<std::string> listener(int domain, const std::string& id) {
  return {AMR_ROBOT_PROCESS, "--domain", std::to_string(domain), "--id", id, "--mode", "listen"};
}

int run(const std::string& command) {
  return std::system(command.c_str());
}

class ServerFilesTest : public ::testing::Test {
 protected:
  std::unique_ptr<ChildProcess> start_server(int domain, const std::string& files) {
    socket_ = dir_.path() / "ctl.sock";
    dir_.write("traffic.yaml", "comm: {domain_id: " + std::to_string(domain) +
                                   ", transport: local}\ncontrol_socket: ctl.sock\n" + files);
    auto server = std::make_unique<ChildProcess>(std::vector<std::string>{
        AMR_TRAFFIC_SERVER, "--config", (dir_.path() / "traffic.yaml").string()});
    const auto deadline = std::chrono::steady_clock::now() + 30s;
    while (std::chrono::steady_clock::now() < deadline) {
      if (traffic::control_request(socket_, "status", 200ms).ok()) {
        return server;
      }
      std::this_thread::sleep_for(50ms);
    }
    ADD_FAILURE() << "amr-traffic-server did not come up";
    return server;
  }
  std::string control(const std::string& request) {
    auto r = traffic::control_request(socket_, request, 20000ms);
    return r ? *r : "error " + r.error().message;
  }

  test_support::TempDir dir_;
  fs::path socket_;
};

TEST_F(ServerFilesTest, RepositoryMapAndAmrMaskFilesArriveBitExactInAnotherProcess) {
  const fs::path maps = test_support::source_dir() / "config" / "maps";
  const auto prohibition = dir_.path() / "keepout.yaml";
  const auto lanes = dir_.path() / "lanes.yaml";
  ASSERT_EQ(
      run(std::string(AMR_TOOL) + " mask --spec " + (maps / "test_corridor_masks.yaml").string() +
          " --prohibition " + prohibition.string() + " --lane " + lanes.string()),
      0);
  auto map = costmap::load_map(maps / "test_corridor.yaml");
  ASSERT_TRUE(map.ok()) << map.error().message;
  auto mask = costmap::load_map(prohibition);
  ASSERT_TRUE(mask.ok()) << mask.error().message;
  auto lane = costmap::load_lane_mask(lanes);
  ASSERT_TRUE(lane.ok()) << lane.error().message;
  std::size_t lane_cells = 0;
  for (const auto v : lane->cells()) {
    lane_cells += v != 65535 ? 1U : 0U;
  }
  ASSERT_GT(lane_cells, 100U) << "amr mask drew the corridor's lanes";

  auto server = start_server(43, "map: " + (maps / "test_corridor.yaml").string() +
                                     "\nprohibition_mask: " + prohibition.string() +
                                     "\nlane_mask: " + lanes.string() + "\n");
  ChildProcess robot(listener(43, "amr_files"));  // joins after everything was published
  EXPECT_TRUE(robot.wait_line(describe("map", 1, map->costs), 20s)) << control("status");
  EXPECT_TRUE(robot.wait_line(describe("mask", 1, mask->costs), 20s)) << control("status");
  EXPECT_TRUE(robot.wait_line(describe("lane", 1, *lane), 20s)) << control("status");
}

/// A 2000 x 2000 lane mask using every direction value 0..35999 and 65535 (no lane).
core::Grid<std::uint16_t> big_lanes(std::uint32_t salt) {
  core::GridGeometry g;
  g.width = 2000;
  g.height = 2000;
  g.resolution_m = 0.05;
  core::Grid<std::uint16_t> lanes(g);
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    const std::size_t v = (i * 7919U + salt) % 36001U;
    lanes[i] = v == 36000U ? std::uint16_t{65535} : static_cast<std::uint16_t>(v);
  }
  return lanes;
}

costmap::MapMetadata lane_metadata() {
  costmap::MapMetadata m;
  m.image = "lanes.png";
  m.resolution_m = 0.05;
  m.mode = costmap::MapMode::raw;
  return m;
}

TEST_F(ServerFilesTest, Big16BitLaneMaskIsBitExactAcrossProcessesAndReloadsLive) {
  const auto yaml = dir_.path() / "lanes.yaml";
  const auto v1 = big_lanes(1);
  ASSERT_TRUE(costmap::write_lane_mask(yaml, lane_metadata(), v1).ok());
  auto read_back = costmap::load_lane_mask(yaml);
  ASSERT_TRUE(read_back.ok()) << read_back.error().message;
  ASSERT_EQ(read_back->cells(), v1.cells()) << "map_io round trip of the 16-bit PNG";

  auto server = start_server(44, "lane_mask: lanes.yaml\n");
  ChildProcess robot(listener(44, "amr_big"));
  ASSERT_TRUE(robot.wait_line(describe("lane", 1, v1), 30s)) << control("status");

  // Live reload of a changed file: version 2 arrives intact.
  const auto v2 = big_lanes(2);
  ASSERT_TRUE(costmap::write_lane_mask(yaml, lane_metadata(), v2).ok());
  const std::string reloaded = control("reload");
  EXPECT_EQ(reloaded.rfind("ok", 0), 0U) << reloaded;
  EXPECT_NE(reloaded.find("lane_mask"), std::string::npos) << reloaded;
  ASSERT_TRUE(robot.wait_line(describe("lane", 2, v2), 30s)) << control("status");

  // An 8-bit image where a 16-bit lane mask belongs: rejected naming the file, nothing sent,
  // and a robot that joins now still gets version 2.
  core::Grid<std::uint8_t> eight(v2.geometry(), 7);
  ASSERT_TRUE(costmap::write_map(
                  dir_.path() / "lanes.yaml",
                  [] {
                    auto m = lane_metadata();
                    m.image = "lanes8.png";
                    return m;
                  }(),
                  eight)
                  .ok());
  const std::string rejected = control("reload");
  EXPECT_EQ(rejected.rfind("error", 0), 0U) << rejected;
  EXPECT_NE(rejected.find("lanes.yaml"), std::string::npos) << rejected;
  EXPECT_NE(control("status").find("lane_mask v2"), std::string::npos);
  ChildProcess late(listener(44, "amr_late"));
  EXPECT_TRUE(late.wait_line(describe("lane", 2, v2), 30s)) << control("status");
  std::this_thread::sleep_for(500ms);
  for (const auto& line : robot.lines()) {
    EXPECT_EQ(line.rfind("grid lane 3", 0), std::string::npos) << "nothing new was published";
  }
}

}  // namespace
}  // namespace amr

int main(int argc, char** argv) {
  return amr::test::run_tests_in_netns(argc, argv);
}
