// kill -9 of a real amr-traffic-server between real robot clients (robot_process: a DDS robot
// port and a RegionClient each), then a restart, with and without a journal. What must hold:
// no region ever has two robots inside; the holder's re-assertion is granted, not queued
// behind the robots that wait for it (issue 17: `QUEUED place 2; narrow held by probe_a`);
// the waiting robots are served in their old order; a ticket addressed to the old server is
// not executed by the new one. Domains 220-231.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <mutex>
#include <thread>

#include "amr/comm/dds_ports.hpp"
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
  return 220 + (static_cast<int>(::getpid()) * 5 + 7 + counter++) % 12;
}

std::string joined(const ChildProcess& p) {
  std::string out;
  for (const auto& l : p.lines()) {
    out += l + "\n";
  }
  return out;
}

struct RestartCase {
  const char* name;
  bool journal;
  /// The server's `robots:` list; empty = the default configuration (the whole grace).
  const char* robots;
  /// Down longer than the participant lease (3 s): the robots see the server go and come
  /// back, and re-assert what they hold (the holder's own region included). Otherwise a
  /// quick restart: they find out from `/region_state` and the replies.
  bool slow;
};

class ServerRestart : public ::testing::TestWithParam<RestartCase> {
 protected:
  void SetUp() override {
    domain_ = unique_domain_id();
    socket_ = (dir_.path() / "ctl.sock").string();
    dir_.write("regions.yaml",
               "- {id: narrow, polygon: [[4, -1], [6, -1], [6, 1], [4, 1]], margin: 0.5}\n");
    std::string yaml =
        "comm: {domain_id: " + std::to_string(domain_) +
        "}\nregions: regions.yaml\ncontrol_socket: ctl.sock\nrobots: " + GetParam().robots + "\n";
    if (GetParam().journal) {
      yaml += "journal: arbiter.journal\n";
    }
    dir_.write("traffic.yaml", yaml);
  }

  std::unique_ptr<ChildProcess> start_server() {
    return test::start_traffic_server(AMR_TRAFFIC_SERVER, dir_.path() / "traffic.yaml", socket_,
                                      15s);
  }
  std::unique_ptr<ChildProcess> robot(const std::string& id, int priority, double from, double to,
                                      double speed) const {
    return std::make_unique<ChildProcess>(std::vector<std::string>{
        AMR_ROBOT_PROCESS, "--domain", std::to_string(domain_), "--id", id, "--priority",
        std::to_string(priority), "--mode", "drive", "--from", std::to_string(from), "--to",
        std::to_string(to), "--speed", std::to_string(speed)});
  }
  std::string status() const { return test::control_status(socket_); }

  int domain_ = 0;
  test_support::TempDir dir_;
  std::string socket_;
};

TEST_P(ServerRestart, KillNineWhileHeldAndQueuedNeitherDoubleGrantsNorDeadlocks) {
  auto server = start_server();
  // ra drives slowly through narrow (x in [4, 6], 13 s inside); rb and rc, higher priority,
  // come the other way and wait for it, rb first.
  auto ra = robot("ra", 1, 3.6, 7.0, 0.15);
  ASSERT_TRUE(ra->wait_line("entered narrow", 20s)) << joined(*ra) << status();
  auto rb = robot("rb", 5, 7.0, 3.0, 0.5);
  ASSERT_TRUE(test::control_status_eventually(socket_, "queue=[rb]", 10s)) << status();
  auto rc = robot("rc", 5, 7.0, 3.0, 0.5);
  ASSERT_TRUE(test::control_status_eventually(socket_, "queue=[rb rc]", 10s)) << status();
  const std::string before = status();
  ASSERT_NE(before.find("narrow  holder=ra"), std::string::npos) << before;
  const auto epoch_line = before.substr(before.find("epoch="));
  const std::string old_epoch = epoch_line.substr(6, epoch_line.find_first_of(" \n") - 6);

  // A ticket written to the old server, delivered to the new one: it must not be executed.
  config::CommConfig comm;
  comm.domain_id = domain_;
  auto probe = std::move(comm::make_dds_robot_port(comm, "probe").value());
  std::mutex m;
  std::vector<traffic::TicketReply> replies;
  comm::RobotHandlers h;
  h.on_ticket_reply = [&](const traffic::TicketReply& r) {
    std::lock_guard lock(m);
    if (r.robot_id == "probe") {
      replies.push_back(r);
    }
  };
  ASSERT_TRUE(probe->start(h).ok());

  server->kill(SIGKILL);
  ASSERT_FALSE(ra->wait_line("left narrow", 0ms)) << "ra left before the crash: too fast";
  if (GetParam().slow) {
    ASSERT_TRUE(ra->wait_line("server absent", 10s)) << joined(*ra);
  } else {
    std::this_thread::sleep_for(500ms);
  }
  ASSERT_FALSE(ra->wait_line("left narrow", 0ms)) << "ra left while the server was down";
  server = start_server();
  const auto restarted = std::chrono::steady_clock::now();

  traffic::Ticket stale{"probe", {"narrow"}, traffic::TicketAction::reserve, 1, 1, 9};
  stale.server_epoch = std::stoull(old_epoch);
  bool denied = false;
  for (int i = 0; i < 100 && !denied; ++i) {
    (void)probe->send_ticket(stale);
    ++stale.seq;
    std::this_thread::sleep_for(100ms);
    std::lock_guard lock(m);
    for (const auto& r : replies) {
      denied = denied || (r.status == traffic::ReplyStatus::denied &&
                          r.reason == traffic::ReplyReason::stale_epoch);
      EXPECT_NE(r.status, traffic::ReplyStatus::granted) << "a stale ticket was executed";
      EXPECT_NE(r.status, traffic::ReplyStatus::queued) << "a stale ticket was executed";
    }
  }
  EXPECT_TRUE(denied) << "no stale_epoch denial for a ticket addressed to epoch " << old_epoch;

  // The holder is never queued for its own region once the server knows where it is
  // (robot_process would drive on regardless: it checks grants only at the hull, so the
  // server's state is what shows it). Before ra's pose has come (the server watches ra only
  // from its first ticket on), ra's re-assertion is just a request, and the grace waits for
  // that pose before it grants anything.
  std::string queued_holder;
  const auto give_up = std::chrono::steady_clock::now() + 40s;
  while (!ra->wait_line("done", 100ms) && std::chrono::steady_clock::now() < give_up) {
    const std::string s = status();
    const auto at = s.find("  narrow  holder=");
    if (at == std::string::npos) {
      continue;
    }
    const std::string line = s.substr(at, s.find('\n', at) - at);
    const std::string queue = line.substr(line.find("queue=[") + 7);
    const bool ra_placed = s.find("\n  ra  x=") != std::string::npos;
    if (ra_placed && queue.find("ra") != std::string::npos && queued_holder.empty()) {
      queued_holder = s;
    }
  }
  EXPECT_TRUE(queued_holder.empty()) << "the holder queued for its own region: " << queued_holder;
  // Everyone gets through, one at a time, in the old order: ra (the holder), rb, rc.
  ASSERT_TRUE(ra->wait_line("done", 0ms)) << "ra (holder) stuck after the restart\n"
                                          << joined(*ra) << status();
  ASSERT_TRUE(rb->wait_line("done", 40s)) << joined(*rb) << status();
  ASSERT_TRUE(rc->wait_line("done", 40s)) << joined(*rc) << status();
  const auto a_left = ra->time_of("left narrow");
  const auto b_in = rb->time_of("entered narrow");
  const auto b_left = rb->time_of("left narrow");
  const auto c_in = rc->time_of("entered narrow");
  EXPECT_LT(a_left, b_in) << "rb entered narrow while ra was inside";
  EXPECT_LT(b_left, c_in) << "rc entered narrow while rb was inside, or before it";
  const auto ms = [&](std::int64_t t) {
    return static_cast<double>(t - restarted.time_since_epoch().count()) * 1e-6;
  };
  std::printf("%s: after restart ra left at %.0f ms, rb in %.0f / out %.0f ms, rc in %.0f ms\n",
              GetParam().name, ms(a_left), ms(b_in), ms(b_left), ms(c_in));
}

INSTANTIATE_TEST_SUITE_P(
    WithAndWithoutJournal, ServerRestart,
    ::testing::Values(RestartCase{"no_journal_default_robots", false, "[]", false},
                      RestartCase{"no_journal_listed_robots_slow", false, "[ra, rb, rc]", true},
                      RestartCase{"journal", true, "[]", false},
                      RestartCase{"journal_slow", true, "[ra, rb, rc]", true}),
    [](const ::testing::TestParamInfo<RestartCase>& param) {
      return std::string(param.param.name);
    });

}  // namespace
}  // namespace amr

int main(int argc, char** argv) {
  if (const int rc = amr::test_support::rerun_in_private_netns(argc, argv); rc >= 0) {
    return rc;
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
