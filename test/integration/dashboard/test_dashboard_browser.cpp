// The dashboard as an operator sees it: headless Chromium loads the page from a running site
// and the test reads what the page shows from its DOM (docs/dashboard.md "Page"). The
// simulator runs at half speed: the waiting phase it looks for then lasts long enough for a
// slow Chromium start on a loaded machine.
//  - a simulator run over Fast DDS (narrow_path): both robots with their ids, the region's
//    holder and queue, the waiting robot's state and what it waits for, the plans;
//  - a real amr-traffic-server with `amr dashboard`: a goal and a release refused without and
//    with a bad token, then done with it (the release through the page's own button), and the
//    page's update latency from a robot's pose stamp to the frame that draws it.
#include <gtest/gtest.h>
#include <httplib.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "amr/comm/dds_ports.hpp"
#include "amr/comm/robot_ops.hpp"
#include "amr/test_support/gate_room.hpp"
#include "amr/test_support/headless_browser.hpp"
#include "amr/test_support/netns.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "child_process.hpp"
#include "server_process.hpp"

namespace amr {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using test::ChildProcess;
using test_support::HeadlessBrowser;

int unique_domain_id() {
  static int counter = 0;
  return 160 + (static_cast<int>(::getpid()) * 3 + counter++) % 10;
}

std::filesystem::path artifacts() {
  std::filesystem::create_directories(AMR_ARTIFACT_DIR);
  return AMR_ARTIFACT_DIR;
}

/// The URL a child printed on a line starting with `prefix` ("" when none in `timeout`).
std::string printed_url(ChildProcess& p, const std::string& prefix,
                        std::chrono::milliseconds timeout) {
  if (!p.wait_line(prefix, timeout, true)) {
    return "";
  }
  for (const auto& l : p.lines()) {
    const auto at = l.find("http://");
    if (l.find(prefix) != std::string::npos && at != std::string::npos) {
      return l.substr(at, l.find('/', at + 7) + 1 - at);
    }
  }
  return "";
}

std::unique_ptr<HeadlessBrowser> open_page(const std::string& url,
                                           const std::filesystem::path& log) {
  test_support::BrowserOptions o;
  o.width = 1400;
  o.height = 800;
  o.log = log;
  auto b = HeadlessBrowser::launch(o);
  if (!b) {
    ADD_FAILURE() << "chromium: " << b.error().message;
    return nullptr;
  }
  if (auto ok = (*b)->navigate(url, 30s); !ok) {
    ADD_FAILURE() << "navigate " << url << ": " << ok.error().message;
    return nullptr;
  }
  return std::move(*b);
}

std::string joined(const ChildProcess& p) {
  std::string out;
  for (const auto& l : p.lines()) {
    out += l + "\n";
  }
  return out;
}

constexpr const char* kRobotIds =
    "[...document.querySelectorAll('#robot-list .robot')].map(e => e.dataset.id)";

TEST(DashboardBrowser, ASimulatorRunShowsRobotsTheRegionsHolderAndQueueAndWhoWaits) {
  test_support::TempDir dir;
  ChildProcess sim({AMR_TOOL, "sim", "--scenario",
                    (test_support::source_dir() / "config/scenarios/narrow_path.yaml").string(),
                    "--out", (dir.path() / "run").string(), "--comm", "dds", "--speed", "0.5",
                    "--domain", std::to_string(unique_domain_id()), "--dashboard", "127.0.0.1:0",
                    "--no-pictures", "--quiet"},
                   /*merge_stderr=*/true);
  const std::string url = printed_url(sim, "amr sim: dashboard at", 60s);
  ASSERT_FALSE(url.empty()) << joined(sim);
  auto page = open_page(url, dir.path() / "chromium.log");
  ASSERT_TRUE(page);

  auto ids = page->wait_for(std::string(kRobotIds) + ".length == 2 && " + kRobotIds, 60s);
  ASSERT_TRUE(ids) << ids.error().message;
  EXPECT_EQ(*ids, json::array({"amr_a", "amr_b"}));
  EXPECT_EQ(*page->evaluate("document.getElementById('robot-count').textContent.trim()"), "2");

  // narrow_path: one robot holds the corridor, the other queues and waits for it.
  auto waiting = page->wait_for(R"JS((() => {
    const region = [...document.querySelectorAll('#region-list .region')]
        .find(e => e.dataset.holder && e.dataset.queue);
    if (!region) return null;
    const waiter = [...document.querySelectorAll('#robot-list .robot')].find(
        e => e.dataset.state === 'waiting_for_region' && e.dataset.waitingFor === region.dataset.id);
    if (!waiter) return null;
    return {region: region.dataset.id, status: region.dataset.status, holder: region.dataset.holder,
            queue: region.dataset.queue, waiting: waiter.dataset.id};
  })())JS",
                                90s);
  ASSERT_TRUE(waiting) << waiting.error().message << "\n" << joined(sim);
  EXPECT_EQ((*waiting)["region"], "narrow");
  EXPECT_EQ((*waiting)["status"], "held");
  EXPECT_EQ((*waiting)["queue"], (*waiting)["waiting"]);
  EXPECT_NE((*waiting)["holder"], (*waiting)["waiting"]);
  // Both plans reached the page (nav_msgs/Path on /<robot>/plan, through the dashboard).
  auto plans = page->wait_for(
      "window.amrDashboard.robots().length == 2 && "
      "window.amrDashboard.robots().every(r => r.plan.length > 1)",
      30s);
  EXPECT_TRUE(plans) << plans.error().message;
  auto events = page->evaluate(
      "[...document.querySelectorAll('#event-list .event')].map(e => e.textContent)");
  ASSERT_TRUE(events);
  EXPECT_NE(events->dump().find("granted narrow"), std::string::npos) << events->dump();
  EXPECT_TRUE(page->screenshot(artifacts() / "dashboard_sim.png"));
  EXPECT_EQ(page->console_errors(), std::vector<std::string>{});
}

constexpr const char* kToken = "dashboard-test-token-0123456789";

/// A 10 m x 3 m room, region "gate" at x in [4, 6]; server and dashboard on one domain.
class OperatorSite : public ::testing::Test {
 protected:
  void SetUp() override {
    domain_ = unique_domain_id();
    comm_.domain_id = domain_;
    test_support::write_gate_room(dir_);
    socket_ = (dir_.path() / "ctl.sock").string();
    dir_.write("traffic.yaml", "comm: {domain_id: " + std::to_string(domain_) +
                                   "}\nmap: room.yaml\nregions: regions.yaml\n"
                                   "control_socket: ctl.sock\nrobots: [probe_a]\n"
                                   "dashboard:\n  address: 127.0.0.1:0\n"
                                   "  operator_actions: true\n  token: " +
                                   kToken + "\n");
  }

  comm::RobotPoseSample pose_at(double x) const {
    comm::RobotPoseSample p;
    p.robot_id = "probe_a";
    p.pose = {x, 1.5, 0.0};
    p.stamp_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                     std::chrono::system_clock::now().time_since_epoch())
                     .count();
    return p;
  }

  httplib::Result post(httplib::Client& c, const std::string& path, const json& body,
                       const std::string& token) {
    httplib::Headers h;
    if (!token.empty()) {
      h.emplace("Authorization", "Bearer " + token);
    }
    return c.Post(path.c_str(), h, body.dump(), "application/json");
  }

  int domain_ = 0;
  config::CommConfig comm_;
  test_support::TempDir dir_;
  std::string socket_;
};

TEST_F(OperatorSite, TokenGuardsTheActionsAndThePageShowsPosesWithinItsLatency) {
  auto server =
      test::start_traffic_server(AMR_TRAFFIC_SERVER, dir_.path() / "traffic.yaml", socket_, 20s);
  ASSERT_TRUE(server);
  ChildProcess dash({AMR_TOOL, "dashboard", "--config", (dir_.path() / "traffic.yaml").string()},
                    /*merge_stderr=*/true);
  const std::string url = printed_url(dash, "amr dashboard: http://", 30s);
  ASSERT_FALSE(url.empty()) << joined(dash);

  // The robot: its pose at 20 Hz with wall-clock stamps (moving), a daemon side that answers
  // goals as amrd does (status with goal_seq and accepted), and a grant of "gate".
  auto robot = std::move(comm::make_dds_robot_port(comm_, "probe_a").value());
  ASSERT_TRUE(robot->start({}));
  auto daemon = std::move(comm::make_dds_daemon_port(comm_, "probe_a").value());
  std::mutex m;
  std::vector<comm::GoalSample> goals;
  comm::DaemonHandlers dh;
  dh.on_goal = [&](const comm::GoalSample& g) {
    std::lock_guard l(m);
    goals.push_back(g);
  };
  ASSERT_TRUE(daemon->start(dh, false));
  std::atomic<bool> moving{true};
  std::thread mover([&] {
    for (int i = 0; moving; ++i) {
      (void)robot->publish_pose(pose_at(5.0 + 0.01 * (i % 50)));
      comm::RobotStatusSample s;
      s.robot_id = "probe_a";
      s.state = "dwelling";
      s.localized = true;
      s.pose = {5.0, 1.5, 0.0};
      {
        std::lock_guard l(m);
        if (!goals.empty()) {
          s.goal_seq = goals.back().seq;
          s.goal_result = "accepted";
        }
      }
      (void)daemon->publish_status(s);
      std::this_thread::sleep_for(50ms);
    }
  });
  traffic::Ticket t{"probe_a", {"gate"}, traffic::TicketAction::reserve, 1, 1, 0, 0, {}};
  bool granted = false;
  for (int i = 0; i < 100 && !granted; ++i) {
    (void)robot->send_ticket(t);
    granted = test::control_status_eventually(socket_, "gate  holder=probe_a", 300ms);
  }
  ASSERT_TRUE(granted) << test::control_status(socket_);

  auto page = open_page(url, dir_.path() / "chromium.log");
  ASSERT_TRUE(page);
  ASSERT_TRUE(page->wait_for(
      "document.querySelector('#region-list .region[data-id=gate]')?.dataset.holder == 'probe_a'",
      30s));
  std::this_thread::sleep_for(6s);  // poses keep coming: the page measures each it draws
  auto latency = page->evaluate("window.amrDashboard.latency()");
  ASSERT_TRUE(latency);
  std::cout << "dashboard latency (pose stamp -> drawn): " << latency->dump() << "\n";
  std::ofstream(artifacts() / "dashboard_latency.json") << latency->dump(2) << "\n";
  EXPECT_GE((*latency)["count"].get<int>(), 30) << "about 20 poses a second for 6 s";

  httplib::Client client(url.substr(7, url.size() - 8));  // host:port
  client.set_read_timeout(10s);
  // Refused: no token, a wrong one. Nothing reaches the robot or the server.
  auto no_token = post(client, "/api/goal", {{"robot", "probe_a"}, {"x", 2.0}, {"y", 1.5}}, "");
  ASSERT_TRUE(no_token);
  EXPECT_EQ(no_token->status, 401);
  auto bad = post(client, "/api/release", {{"region", "gate"}}, "dashboard-test-token-012345678X");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 403);
  auto alive = post(client, "/api/release", {{"region", "gate"}}, kToken);
  ASSERT_TRUE(alive);
  EXPECT_EQ(alive->status, 409) << "probe_a is alive: its region is not an operator's to free";
  EXPECT_TRUE(dash.wait_line("amr dashboard: refused POST /api/release", 5s, true));
  {
    std::lock_guard l(m);
    EXPECT_TRUE(goals.empty());
  }
  EXPECT_TRUE(test::control_status_eventually(socket_, "gate  holder=probe_a", 1s));
  // With the token: a goal reaches the robot, and the answer comes back from its status.
  auto goal = post(client, "/api/goal", {{"robot", "probe_a"}, {"x", 2.0}, {"y", 1.5}}, kToken);
  ASSERT_TRUE(goal);
  EXPECT_EQ(goal->status, 200) << goal->body;
  EXPECT_NE(goal->body.find("accepted by probe_a"), std::string::npos) << goal->body;
  {
    std::lock_guard l(m);
    ASSERT_EQ(goals.size(), 1U);
    EXPECT_DOUBLE_EQ(goals[0].goal.x, 2.0);
  }

  // The robot dies inside "gate": the page shows the region held by a lost robot, and its
  // Release button with the token frees it.
  moving = false;
  mover.join();
  robot.reset();
  daemon.reset();
  ASSERT_TRUE(page->wait_for(
      "document.querySelector('#region-list .region[data-id=gate]')?.dataset.status == 'lost' && "
      "!!document.querySelector('button.release[data-region=gate]')",
      30s));
  ASSERT_TRUE(page->evaluate(std::string("(() => { const t = document.getElementById('token');"
                                         " t.value = '") +
                             kToken +
                             "'; t.dispatchEvent(new Event('input')); t.dispatchEvent(new "
                             "Event('change'));"
                             " document.querySelector('button.release[data-region=gate]').click();"
                             " return true; })()"));
  auto result = page->wait_for(
      "(() => { const r = document.getElementById('action-result');"
      " return r && r.textContent.includes('release') ? r.textContent : null; })()",
      15s);
  ASSERT_TRUE(result) << result.error().message << "\n" << joined(dash);
  EXPECT_TRUE(test::control_status_eventually(socket_, "gate  holder=-", 10s))
      << test::control_status(socket_);
  EXPECT_TRUE(page->wait_for(
      "document.querySelector('#region-list .region[data-id=gate]')?.dataset.status == 'free'",
      15s));
  EXPECT_TRUE(page->screenshot(artifacts() / "dashboard_operator.png"));
  EXPECT_EQ(page->console_errors(), std::vector<std::string>{});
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
