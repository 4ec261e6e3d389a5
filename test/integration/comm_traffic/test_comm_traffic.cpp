// Server + robot processes over real Fast DDS (local profile). When run as root the whole
// test re-executes itself inside a fresh network namespace (loopback only), so nothing it
// sends can leave the machine or meet other tests; otherwise it uses the host loopback.
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>
#include <thread>

#include "amr/comm/dds_ports.hpp"
#include "amr/test_support/netns.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "amr/traffic/control_channel.hpp"
#include "child_process.hpp"
#include "server_node.hpp"
#include "server_process.hpp"

namespace amr {
namespace {

using namespace std::chrono_literals;
using test::ChildProcess;

int unique_domain_id() {
  static int counter = 0;
  return 100 + (static_cast<int>(::getpid()) * 5 + counter++) % 120;
}

std::vector<std::string> robot(int domain, const std::string& id, const std::string& mode,
                               std::vector<std::string> extra = {}) {
  std::vector<std::string> argv{AMR_ROBOT_PROCESS, "--domain", std::to_string(domain), "--id", id,
                                "--mode",          mode};
  argv.insert(argv.end(), extra.begin(), extra.end());
  return argv;
}

/// A region "narrow" on x in [4, 6], y in [-1, 1], margin 0.5.
class ServerFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = unique_domain_id();
    dir_.write("regions.yaml",
               "- {id: narrow, polygon: [[4, -1], [6, -1], [6, 1], [4, 1]], margin: 0.5}\n");
    socket_ = (dir_.path() / "ctl.sock").string();
    dir_.write("traffic.yaml", "comm: {domain_id: " + std::to_string(domain_) +
                                   "}\nregions: regions.yaml\njournal: arbiter.journal\n"
                                   "control_socket: ctl.sock\nrelay_rate_hz: 20\n");
  }
  std::unique_ptr<ChildProcess> start_server() {
    return test::start_traffic_server(AMR_TRAFFIC_SERVER, dir_.path() / "traffic.yaml", socket_,
                                      10s);
  }
  std::string status() { return test::control_status(socket_); }
  bool status_eventually(const std::string& needle, std::chrono::milliseconds timeout) {
    return test::control_status_eventually(socket_, needle, timeout);
  }

  int domain_ = 0;
  test_support::TempDir dir_;
  std::string socket_;
};

TEST_F(ServerFixture, ContestedRegionGoesToHigherPriorityThenHandsOverAndPosesAreRelayed) {
  auto server = start_server();
  // c holds the region first and drives out slowly; a (priority 1) and b (priority 5)
  // arrive from both sides meanwhile and queue. c holds it for about 9 s: with DDS Security
  // (the _secure variant) each new participant's handshake takes seconds under ASan, and b's
  // ticket must still find the region held.
  ChildProcess c(robot(domain_, "amr_c", "drive",
                       {"--from", "5", "--to", "7.2", "--speed", "0.25", "--priority", "0"}));
  ASSERT_TRUE(c.wait_line("granted narrow", 10s)) << status();
  ChildProcess a(robot(domain_, "amr_a", "drive",
                       {"--from", "2", "--to", "9", "--speed", "1.5", "--priority", "1"}));
  ChildProcess b(robot(domain_, "amr_b", "drive",
                       {"--from", "8.5", "--to", "1", "--speed", "1.5", "--priority", "5"}));
  ChildProcess watcher(robot(domain_, "amr_w", "listen"));
  EXPECT_TRUE(watcher.wait_line("fleet amr_a alive", 10s)) << "pose relay via /multi_robot";
  ASSERT_TRUE(b.wait_line("done", 40s)) << status();
  ASSERT_TRUE(a.wait_line("done", 20s)) << status();
  const auto b_entered = b.time_of("entered narrow");
  const auto a_entered = a.time_of("entered narrow");
  const auto b_left = b.time_of("left narrow");
  ASSERT_GT(b_entered, 0);
  ASSERT_GT(a_entered, 0);
  EXPECT_LT(b_entered, a_entered) << "the higher priority passes first";
  EXPECT_LT(b_left, a_entered) << "one robot in the region at a time";
  EXPECT_TRUE(status_eventually("narrow  holder=-", 5s)) << status();
  EXPECT_GT(watcher.time_of("reply to amr_b"), 0) << "by default every robot reads every reply";
}

TEST_F(ServerFixture, WithRepliesPerRobotOnlyTheRobotAskingReadsItsReplies) {
  // In the _secure variant the permissions must let the server write and only that robot
  // read rt/<robot>/ticket_reply.
  dir_.write("traffic.yaml", "comm: {domain_id: " + std::to_string(domain_) +
                                 "}\nregions: regions.yaml\ncontrol_socket: ctl.sock\n"
                                 "ticket_reply_per_robot: true\nrobots: [amr_a, amr_b, amr_w]\n");
  auto server = start_server();
  ChildProcess watcher(robot(domain_, "amr_w", "listen"));
  ASSERT_TRUE(watcher.wait_line("server present", 15s)) << status();
  ChildProcess a(robot(domain_, "amr_a", "drive",
                       {"--from", "2", "--to", "8", "--speed", "1", "--priority", "1"}));
  ChildProcess b(robot(domain_, "amr_b", "drive",
                       {"--from", "8.5", "--to", "1", "--speed", "1", "--priority", "5"}));
  ASSERT_TRUE(a.wait_line("done", 40s)) << status();
  ASSERT_TRUE(b.wait_line("done", 40s)) << status();
  EXPECT_GT(a.time_of("granted narrow"), 0);
  EXPECT_GT(b.time_of("granted narrow"), 0);
  EXPECT_LT(a.time_of("reply to amr_b"), 0) << "amr_a read a reply to amr_b";
  EXPECT_LT(b.time_of("reply to amr_a"), 0) << "amr_b read a reply to amr_a";
  for (const char* other : {"reply to amr_a", "reply to amr_b"}) {
    EXPECT_LT(watcher.time_of(other), 0) << "the watcher read: " << other;
  }
}

TEST_F(ServerFixture, KilledHolderIsHeldByLostUntilOperatorRelease) {
  auto server = start_server();
  auto holder = std::make_unique<ChildProcess>(
      robot(domain_, "amr_h", "hold", {"--from", "2", "--to", "5", "--speed", "3"}));
  ASSERT_TRUE(holder->wait_line("entered narrow", 15s)) << status();
  std::this_thread::sleep_for(1s);  // parked at x = 5, its pose reported
  holder->kill(SIGKILL);
  ASSERT_TRUE(status_eventually("holder=amr_h (held by lost robot)", 15s)) << status();
  EXPECT_NE(status().find("amr_h  x=5"), std::string::npos) << status();
  EXPECT_NE(status().find("LOST"), std::string::npos) << status();
  auto r = traffic::control_request(socket_, "release narrow", 2000ms);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->rfind("ok", 0), 0U) << *r;
  EXPECT_TRUE(status_eventually("narrow  holder=-", 3s)) << status();
  r = traffic::control_request(socket_, "release nowhere", 2000ms);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->rfind("error", 0), 0U) << *r;
}

TEST_F(ServerFixture, ServerRestartRestoresGrants) {
  auto server = start_server();
  ChildProcess holder(
      robot(domain_, "amr_h", "hold", {"--from", "2", "--to", "5", "--speed", "3"}));
  ASSERT_TRUE(holder.wait_line("entered narrow", 15s)) << status();
  server->kill(SIGKILL);
  server = start_server();
  const std::string restored = status();
  EXPECT_NE(restored.find("narrow  holder=amr_h"), std::string::npos) << restored;
  // The robot notices the restart and re-asserts: the grant is confirmed, nobody else got it.
  EXPECT_TRUE(status_eventually("narrow  holder=amr_h  queue", 15s)) << status();
}

TEST_F(ServerFixture, WithARelayRadiusEachRobotHearsItsNeighboursOnItsOwnFleetTopic) {
  // Heartbeat (the whole fleet on /multi_robot) every 20 s: within the test's 15 s a robot can
  // only have heard of another one through /<robot>/fleet. In the _secure variant this also
  // needs the permissions to let the server write and only that robot read rt/<robot>/fleet.
  dir_.write("traffic.yaml", "comm: {domain_id: " + std::to_string(domain_) +
                                 "}\nregions: regions.yaml\ncontrol_socket: ctl.sock\n"
                                 "relay_rate_hz: 0.05\nrelay_radius_m: 3\n"
                                 "robots: [amr_a, amr_b, amr_c]\n");
  auto server = start_server();
  const std::vector<std::string> at_y{"--y", "10", "--speed", "1"};
  auto hold_at = [&](const std::string& id, const std::string& x) {
    std::vector<std::string> extra{"--from", x, "--to", x};
    extra.insert(extra.end(), at_y.begin(), at_y.end());
    return robot(domain_, id, "hold", extra);
  };
  ChildProcess c(hold_at("amr_c", "30"));  // far from both
  ChildProcess a(hold_at("amr_a", "0"));
  ASSERT_TRUE(c.wait_line("server present", 15s)) << status();
  ASSERT_TRUE(a.wait_line("server present", 15s)) << status();
  ChildProcess b(hold_at("amr_b", "1.5"));
  EXPECT_TRUE(a.wait_line("fleet amr_b alive", 15s)) << status();
  EXPECT_TRUE(b.wait_line("fleet amr_a alive", 15s)) << status();
  EXPECT_LT(a.time_of("fleet amr_c alive"), 0) << "amr_c is 30 m away: not in amr_a's list";
  EXPECT_LT(c.time_of("fleet amr_a alive"), 0) << "nor amr_a in amr_c's";
}

TEST(InProcessServerNode, LateJoinerReceivesMapAnd2000x2000MaskIntact) {
  traffic::TrafficConfig config;
  config.comm.domain_id = unique_domain_id();
  config.map = "code:map";
  config.prohibition_mask = "code:mask";
  traffic::MapSources sources;
  auto make = [](int w, int h, int salt) {
    core::GridGeometry g;
    g.width = w;
    g.height = h;
    g.resolution_m = 0.05;
    core::Grid<std::uint8_t> grid(g);
    for (std::size_t i = 0; i < grid.size(); ++i) {
      grid[i] = static_cast<std::uint8_t>((i * 7 + static_cast<std::size_t>(salt)) % 255);
    }
    return grid;
  };
  sources.grid8 = [&](const std::filesystem::path& p) -> core::Result<core::Grid<std::uint8_t>> {
    return p == "code:map" ? make(300, 200, 1) : make(2000, 2000, 2);
  };
  auto port = comm::make_dds_server_port(config.comm);
  ASSERT_TRUE(port.ok()) << port.error().message;
  core::SteadyClock clock;
  tools::TrafficServerNode node(config, sources, **port, clock);
  ASSERT_TRUE(node.start().ok());
  std::atomic<bool> stop{false};
  std::thread spin([&] {
    while (!stop) {
      node.process_events();
      node.tick();
      std::this_thread::sleep_for(5ms);
    }
  });
  std::this_thread::sleep_for(500ms);  // published well before the robot exists
  auto checksum = [](const core::Grid<std::uint8_t>& g) {
    std::uint64_t h = 1469598103934665603ULL;
    for (const auto v : g.cells()) {
      h = (h ^ v) * 1099511628211ULL;
    }
    return std::to_string(h);
  };
  ChildProcess late(robot(config.comm.domain_id, "amr_late", "listen"));
  EXPECT_TRUE(late.wait_line("grid map 1 300x200 " + checksum(make(300, 200, 1)), 15s));
  EXPECT_TRUE(late.wait_line("grid mask 1 2000x2000 " + checksum(make(2000, 2000, 2)), 15s));
  stop = true;
  spin.join();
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
