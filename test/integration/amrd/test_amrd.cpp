// amrd over real Fast DDS: a real amr-traffic-server, amrd on emulated wheel modules
// (--can virtual) and `amr ctl` as separate processes. As root the test re-runs itself in a
// private network namespace (loopback only); otherwise the local profile keeps it on
// shared memory and 127.0.0.1. Domains 140-159.
#include "amrd_fixture.hpp"

namespace amr {
namespace {

TEST_F(AmrdFixture, GoalFromCtlIsDrivenToThroughTheRegionAndStatusShowsIt) {
  auto server = start_server();
  auto amrd = start_amrd();
  // Its plan on /amr_a/plan (nav_msgs/Path, for the dashboard and rviz2), as an operator reads it.
  config::CommConfig c;
  c.domain_id = domain_;
  auto op = std::move(comm::make_dds_operator_port(c, "plan_watcher").value());
  std::mutex plan_mutex;
  std::optional<comm::PlanSample> plan;
  ASSERT_TRUE(op->watch_plan("amr_a", [&](const comm::PlanSample& p) {
    const std::lock_guard l(plan_mutex);
    if (!p.poses.empty()) {
      plan = p;
    }
  }));
  int st = -1;
  const std::string reply = ctl("goto amr_a 8.5 1.5 0", st);
  ASSERT_EQ(WEXITSTATUS(st), 0) << reply << joined(*amrd);
  EXPECT_EQ(reply.rfind("ok goal ", 0), 0U) << reply;
  EXPECT_NE(reply.find("accepted by amr_a: (8.500, 1.500, 0.000)"), std::string::npos) << reply;
  EXPECT_TRUE(amrd->wait_line("amrd: goal ", 5s, true)) << joined(*amrd);
  EXPECT_TRUE(robots_eventually("state=driving", 10s)) << joined(*amrd);
  const auto plan_by = std::chrono::steady_clock::now() + 10s;
  for (bool got = false; !got && std::chrono::steady_clock::now() < plan_by;) {
    std::this_thread::sleep_for(50ms);
    const std::lock_guard l(plan_mutex);
    got = plan.has_value();
  }
  {
    const std::lock_guard l(plan_mutex);
    ASSERT_TRUE(plan) << "no plan on /amr_a/plan";
    EXPECT_EQ(plan->frame_id, "map");
    EXPECT_NEAR(plan->poses.back().x, 8.5, 0.1);
    EXPECT_NEAR(plan->poses.back().y, 1.5, 0.1);
    EXPECT_GT(plan->stamp_ns, 1'700'000'000'000'000'000) << "wall-clock stamps, as amrd's status";
  }
  // On its way the robot holds the gate (tickets over DDS), and its pose reaches the server.
  EXPECT_TRUE(server_status_eventually("gate  holder=amr_a", 30s)) << server_status();
  ASSERT_TRUE(amrd->wait_line("amrd: goal reached at", 90s, true)) << joined(*amrd);
  EXPECT_TRUE(robots_eventually("step=1/1 (done)", 5s));
  int rs = -1;
  const std::string robots = ctl("robots amr_a", rs);
  EXPECT_EQ(WEXITSTATUS(rs), 0) << robots;
  EXPECT_NE(robots.find("amr_a  state=idle  x=8."), std::string::npos) << robots;
  EXPECT_NE(robots.find("faults=-"), std::string::npos) << robots;
  EXPECT_TRUE(server_status_eventually("gate  holder=-", 10s)) << server_status();
  EXPECT_TRUE(server_status_eventually("amr_a  x=8.", 5s)) << server_status();
  EXPECT_EQ(amrd->signal_and_wait(SIGINT, 20s), 0) << joined(*amrd);
}

TEST_F(AmrdFixture, SigintWhileHoldingTheRegionReleasesItAndStopsTheWheels) {
  auto server = start_server();
  auto amrd = start_amrd();
  int st = -1;
  const std::string reply = ctl("goto amr_a 5 1.5 0", st);
  ASSERT_EQ(WEXITSTATUS(st), 0) << reply << joined(*amrd);
  ASSERT_TRUE(amrd->wait_line("amrd: goal reached at", 60s, true)) << joined(*amrd);
  ASSERT_TRUE(server_status_eventually("gate  holder=amr_a", 5s)) << server_status();
  const int status = amrd->signal_and_wait(SIGINT, 20s);
  ASSERT_TRUE(WIFEXITED(status)) << status << "\n" << joined(*amrd);
  EXPECT_EQ(WEXITSTATUS(status), 0) << joined(*amrd);
  EXPECT_TRUE(has_line_containing(*amrd, "shutdown: releasing gate (granted)")) << joined(*amrd);
  EXPECT_TRUE(has_line_containing(*amrd, "shutdown: released gate (confirmed by the traffic"))
      << joined(*amrd);
  EXPECT_TRUE(has_line_containing(*amrd, "shutdown: wheels stopped, drives disabled"))
      << joined(*amrd);
  EXPECT_TRUE(has_line_containing(*amrd, "exit 0 after SIGINT")) << joined(*amrd);
  EXPECT_TRUE(server_status_eventually("gate  holder=-", 5s)) << server_status();
}

TEST_F(AmrdFixture, SigtermWhileDrivingThroughTheRegionStopsTheWheelsAndReleases) {
  auto server = start_server();
  auto amrd = start_amrd();
  int st = -1;
  ctl("goto amr_a 8.5 1.5 0", st);
  ASSERT_EQ(WEXITSTATUS(st), 0) << joined(*amrd);
  ASSERT_TRUE(server_status_eventually("gate  holder=amr_a", 30s)) << server_status();
  ASSERT_TRUE(robots_eventually("state=driving", 5s)) << joined(*amrd);
  const int status = amrd->signal_and_wait(SIGTERM, 20s);
  ASSERT_TRUE(WIFEXITED(status)) << status << "\n" << joined(*amrd);
  EXPECT_EQ(WEXITSTATUS(status), 0) << joined(*amrd);
  EXPECT_TRUE(has_line_containing(*amrd, "shutdown: released gate (confirmed")) << joined(*amrd);
  // The emulated modules themselves (the "hardware") stand still with zero target, powered off.
  EXPECT_TRUE(has_line_containing(
      *amrd,
      "shutdown: emulated modules: left 402=ready to switch on target=0 v=0.0, right 402=ready "
      "to switch on target=0 v=0.0"))
      << joined(*amrd);
  EXPECT_FALSE(has_line_containing(*amrd, "still moving")) << joined(*amrd);
  EXPECT_TRUE(has_line_containing(*amrd, "exit 0 after SIGTERM")) << joined(*amrd);
  EXPECT_TRUE(server_status_eventually("gate  holder=-", 5s)) << server_status();
}

/// A goal straight on the wire, bypassing amr ctl's own checks (NaN and all).
void publish_raw_goal(int domain, const std::string& topic_robot, const std::string& robot_id,
                      std::uint64_t seq, double x) {
  config::CommConfig c;
  c.domain_id = domain;
  auto p = comm::Participant::create(c, "raw_goal_sender");
  ASSERT_TRUE(p) << p.error().message;
  auto w = comm::Writer<msg::Goal, msg::GoalPubSubType>::create(*p, comm::Topic::goal, topic_robot);
  ASSERT_TRUE(w) << w.error().message;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while ((*w)->matched() == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_GT((*w)->matched(), 0);
  msg::Goal g;
  g.robot_id(robot_id);
  g.seq(seq);
  g.x_m(x);
  g.y_m(1.5);
  g.yaw_rad(0.0);
  ASSERT_TRUE((*w)->write(g));
  std::this_thread::sleep_for(500ms);  // reliable: let it be acknowledged before teardown
}

TEST_F(AmrdFixture, BadGoalsAreRejectedWithTheirReasonAndTheRobotKeepsRunning) {
  auto server = start_server();
  auto amrd = start_amrd();
  int st = -1;
  std::string out = ctl("goto amr_a 50 1.5 0", st);
  EXPECT_EQ(WEXITSTATUS(st), 1) << out;
  EXPECT_NE(out.find("rejected by amr_a: goal (50, 1.5): outside the map (200 x 60 cells"),
            std::string::npos)
      << out;
  EXPECT_TRUE(has_line_containing(*amrd, "rejected: goal (50, 1.5): outside the map"))
      << joined(*amrd);

  out = ctl("goto amr_a 0.02 1.5 0", st);  // the wall column
  EXPECT_EQ(WEXITSTATUS(st), 1) << out;
  EXPECT_NE(out.find("on an occupied map cell (cost 254"), std::string::npos) << out;

  out = ctl("goto amr_a nan 1.5 0", st);  // amr ctl refuses to send it at all
  EXPECT_EQ(WEXITSTATUS(st), 2) << out;
  EXPECT_NE(out.find("goto: X: expected a finite number, got \"nan\""), std::string::npos) << out;

  publish_raw_goal(domain_, "amr_a", "amr_a", 77, std::nan(""));
  EXPECT_TRUE(
      amrd->wait_line("amrd: goal 77 rejected: goal.x_m: expected a finite number, got nan", 10s))
      << joined(*amrd);
  EXPECT_TRUE(robots_eventually("goal=77 rejected (goal.x_m: expected a finite number", 5s));
  publish_raw_goal(domain_, "amr_a", "amr_b", 78, 2.0);  // another robot's goal on our topic
  EXPECT_TRUE(amrd->wait_line(
      "amrd: goal 78 rejected: goal.robot_id: \"amr_b\" on the goal topic of amr_a", 10s))
      << joined(*amrd);

  // Still running and still taking goals.
  out = ctl("goto amr_a 2.5 1.5 0", st);
  EXPECT_EQ(WEXITSTATUS(st), 0) << out << joined(*amrd);
  EXPECT_TRUE(amrd->wait_line("amrd: goal reached at", 60s, true)) << joined(*amrd);
  EXPECT_EQ(amrd->signal_and_wait(SIGINT, 20s), 0) << joined(*amrd);
}

TEST_F(AmrdFixture, ScansOnTheLidarTopicThatFailTheChecksAreDroppedWithTheReason) {
  auto server = start_server();
  auto amrd = start_amrd("topic");
  config::CommConfig c;
  c.domain_id = domain_;
  auto p = comm::Participant::create(c, "raw_scan_sender");
  ASSERT_TRUE(p) << p.error().message;
  auto w = comm::Writer<msg::LaserScan, msg::LaserScanPubSubType>::create(*p, comm::Topic::scan,
                                                                          "amr_a");
  ASSERT_TRUE(w) << w.error().message;
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while ((*w)->matched() == 0 && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_GT((*w)->matched(), 0) << "amrd --lidar topic reads /amr_a/scan";
  msg::LaserScan scan;
  scan.angle_increment_rad(0.01F);
  scan.range_min_m(0.1F);
  scan.range_max_m(0.05F);  // below range_min
  scan.ranges_m(std::vector<float>(90, 1.0F));
  // Best effort: send a few, one is enough.
  for (int i = 0; i < 5 && !has_line_containing(*amrd, "dropped a message"); ++i) {
    ASSERT_TRUE((*w)->write(scan));
    std::this_thread::sleep_for(200ms);
  }
  EXPECT_TRUE(amrd->wait_line(
      "amrd: dropped a message on /<robot>/scan: scan.range_max_m: expected finite and > "
      "range_min_m >= 0, got [0.100000, 0.050000] (1 so far)",
      5s, true))
      << joined(*amrd);
  int st = -1;
  const std::string robots = ctl("robots amr_a", st);
  EXPECT_EQ(WEXITSTATUS(st), 0) << robots;
  EXPECT_NE(robots.find("faults=-"), std::string::npos) << robots;
  EXPECT_EQ(amrd->signal_and_wait(SIGINT, 20s), 0) << joined(*amrd);
}

TEST_F(AmrdFixture, TheDwaFileIsReloadedOnChangeAndOnSighupAndABadEditKeepsTheSet) {
  const auto dwa = dir_.write("dwa.yaml", "max_vel_x: 0.5\n");
  auto server = start_server();
  auto argv = amrd_argv();
  argv.insert(argv.end(), {"--dwa", dwa.string()});
  ChildProcess amrd(argv, true);
  ASSERT_TRUE(amrd.wait_line("amrd: ready", 40s, true)) << joined(amrd);
  // A bad edit: reported with the key, the running set (1) stays.
  std::this_thread::sleep_for(1100ms);  // a new mtime even on coarse-stamp filesystems
  dir_.write("dwa.yaml", "max_vel_x: -1\n");
  ASSERT_TRUE(amrd.wait_line("amrd: dwa: " + dwa.string() + " rejected, set 1 stays: ", 10s, true))
      << joined(amrd);
  EXPECT_TRUE(has_line_containing(amrd, "max_vel_x: expected a number >= 0")) << joined(amrd);
  // A good edit is taken by itself; SIGHUP re-reads the file unchanged.
  std::this_thread::sleep_for(1100ms);
  dir_.write("dwa.yaml", "max_vel_x: 0.2\n");
  EXPECT_TRUE(amrd.wait_line("amrd: dwa: " + dwa.string() + " reloaded (set 2)", 10s))
      << joined(amrd);
  amrd.signal(SIGHUP);
  EXPECT_TRUE(amrd.wait_line("amrd: dwa: " + dwa.string() + " reloaded (set 3)", 10s))
      << joined(amrd);
  // The robot still drives (at the new limit; the limit itself: test_robot_node_threaded).
  int st = -1;
  const std::string out = ctl("goto amr_a 2.0 1.5 0", st);
  EXPECT_EQ(WEXITSTATUS(st), 0) << out << joined(amrd);
  EXPECT_TRUE(amrd.wait_line("amrd: goal reached at", 60s, true)) << joined(amrd);
  EXPECT_EQ(amrd.signal_and_wait(SIGINT, 20s), 0) << joined(amrd);
}

TEST_F(AmrdFixture, StartUpFailuresNameTheirCause) {
  // No traffic server: no /map.
  {
    auto argv = amrd_argv();
    argv.insert(argv.end(), {"--map-timeout-s", "2"});
    ChildProcess amrd(argv, true);
    EXPECT_EQ(amrd.wait_exit(30s), 1 << 8) << joined(amrd);
    EXPECT_TRUE(has_line_containing(amrd, "no /map from the traffic server within 2"))
        << joined(amrd);
  }
  // A robot.yaml key that does not exist.
  {
    dir_.write("bad.yaml", "control: {rate_hzz: 100}\n");
    auto argv = amrd_argv();
    argv[2] = (dir_.path() / "bad.yaml").string();
    ChildProcess amrd(argv, true);
    EXPECT_EQ(amrd.wait_exit(20s), 1 << 8) << joined(amrd);
    EXPECT_TRUE(has_line_containing(amrd, "bad.yaml")) << joined(amrd);
    EXPECT_TRUE(has_line_containing(amrd, "rate_hzz")) << joined(amrd);
  }
  // A CAN interface that does not exist (this kernel may not even have AF_CAN).
  {
    auto argv = amrd_argv();
    argv[6] = "nosuchcan0";
    ChildProcess amrd(argv, true);
    EXPECT_EQ(amrd.wait_exit(20s), 1 << 8) << joined(amrd);
    EXPECT_TRUE(has_line_containing(amrd, "amrd: --can nosuchcan0: ")) << joined(amrd);
  }
  // An invalid --dwa file at start-up.
  {
    dir_.write("bad_dwa.yaml", "vx_samples: 0\n");
    auto argv = amrd_argv();
    argv.insert(argv.end(), {"--dwa", (dir_.path() / "bad_dwa.yaml").string()});
    auto server = start_server();
    ChildProcess amrd(argv, true);
    EXPECT_EQ(amrd.wait_exit(40s), 1 << 8) << joined(amrd);
    EXPECT_TRUE(has_line_containing(amrd, "--dwa: ")) << joined(amrd);
    EXPECT_TRUE(has_line_containing(amrd, "vx_samples")) << joined(amrd);
  }
  // Usage.
  {
    auto argv = amrd_argv("laser");
    ChildProcess amrd(argv, true);
    EXPECT_EQ(amrd.wait_exit(20s), 2 << 8) << joined(amrd);
    EXPECT_TRUE(has_line_containing(amrd, "--lidar: expected topic or none, got \"laser\""))
        << joined(amrd);
  }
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
