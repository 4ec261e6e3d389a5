// A real amr-traffic-server process without a journal (issue 17, part 2): a late joiner
// receives `/region_state` at once, before any ticket; a robot whose pose writer is deleted
// while its participant lives is marked lost, with a log line. Domains 220-231.
#include <gtest/gtest.h>

#include <chrono>
#include <mutex>
#include <thread>

#include "amr/comm/converters.hpp"
#include "amr/comm/dds_ports.hpp"
#include "amr/comm/typed_pubsub.hpp"
#include "amr/msg/amr_msgsPubSubTypes.h"
#include "amr/test_support/netns.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "child_process.hpp"
#include "server_process.hpp"

namespace amr {
namespace {

using namespace std::chrono_literals;
using test::ChildProcess;

int unique_domain_id() {
  static int counter = 0;
  return 220 + (static_cast<int>(::getpid()) * 5 + 3 + counter++) % 12;
}

std::string joined(const ChildProcess& p) {
  std::string out;
  for (const auto& l : p.lines()) {
    out += l + "\n";
  }
  return out;
}

class ServerStart : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = unique_domain_id();
    comm_.domain_id = domain_;
    socket_ = (dir_.path() / "ctl.sock").string();
    dir_.write("regions.yaml",
               "- {id: narrow, polygon: [[4, -1], [6, -1], [6, 1], [4, 1]], margin: 0.5}\n"
               "- {id: dock, polygon: [[10, 0], [12, 0], [12, 2]], margin: 0.3}\n");
    dir_.write("traffic.yaml", "comm: {domain_id: " + std::to_string(domain_) +
                                   "}\nregions: regions.yaml\ncontrol_socket: ctl.sock\n"
                                   "robots: [amr_x]\n");
  }
  /// The server with its stderr (the log) collected; up once its control socket answers.
  std::unique_ptr<ChildProcess> start_server() {
    auto server = std::make_unique<ChildProcess>(
        std::vector<std::string>{AMR_TRAFFIC_SERVER, "--config",
                                 (dir_.path() / "traffic.yaml").string()},
        true);
    EXPECT_TRUE(test::control_status_eventually(socket_, "regions:", 15s)) << joined(*server);
    return server;
  }

  int domain_ = 0;
  config::CommConfig comm_;
  test_support::TempDir dir_;
  std::string socket_;
};

TEST_F(ServerStart, ALateJoinerGetsTheRegionStateWithoutAJournalAndBeforeAnyTicket) {
  auto server = start_server();
  std::this_thread::sleep_for(1s);  // the server is up and has published; nobody asked yet
  auto late = std::move(comm::make_dds_robot_port(comm_, "late").value());
  std::mutex m;
  std::optional<std::vector<traffic::RegionStatus>> state;
  comm::RobotHandlers h;
  h.on_region_state = [&](const std::vector<traffic::RegionStatus>& s) {
    std::lock_guard lock(m);
    state = s;
  };
  ASSERT_TRUE(late->start(h).ok());
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < deadline) {
    std::lock_guard lock(m);
    if (state) {
      break;
    }
    std::this_thread::sleep_for(20ms);
  }
  std::lock_guard lock(m);
  ASSERT_TRUE(state) << "no /region_state for a late joiner\n" << joined(*server);
  ASSERT_EQ(state->size(), 2U);
  EXPECT_EQ((*state)[0].region_id, "narrow");
  EXPECT_EQ((*state)[1].region_id, "dock");
  EXPECT_TRUE((*state)[0].holder.empty());
  EXPECT_TRUE((*state)[0].queue.empty());
}

TEST_F(ServerStart, ARobotWhosePoseWriterIsDeletedIsLostWithALogLine) {
  auto server = start_server();
  auto robot = comm::Participant::create(comm_, "amr_x").value();
  auto w = std::move(comm::Writer<msg::RobotPose, msg::RobotPosePubSubType>::create(
                         robot, comm::Topic::pose, "amr_x")
                         .value());
  const auto pose = comm::to_msg(comm::RobotPoseSample{"amr_x", {1, 1, 0}, {}, 0.3, 1}).value();
  bool alive = false;
  for (int i = 0; i < 100 && !alive; ++i) {
    w->write(pose);
    alive = test::control_status(socket_).find("amr_x  x=1 y=1 yaw=0  alive") != std::string::npos;
    std::this_thread::sleep_for(50ms);
  }
  ASSERT_TRUE(alive) << test::control_status(socket_) << joined(*server);
  const auto deleted = std::chrono::steady_clock::now();
  w.reset();  // the participant stays and keeps asserting its (automatic) liveliness
  EXPECT_TRUE(test::control_status_eventually(socket_, "amr_x  x=1 y=1 yaw=0  LOST", 5s))
      << test::control_status(socket_);
  const double s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - deleted).count();
  std::printf("amr_x marked LOST %.2f s after its pose writer was deleted\n", s);
  EXPECT_TRUE(
      server->wait_line("amr-traffic-server: amr_x: pose writer lost (liveliness lapsed, or the "
                        "writer is gone): LOST",
                        2s))
      << joined(*server);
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
