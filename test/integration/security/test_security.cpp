// DDS Security between real processes (local profile, domains 50-59): a secure
// amr-traffic-server, robots with identities from `amr keystore`, and intruders without a
// certificate, with a foreign CA's, with an expired one, or with another robot's name.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "amr/test_support/gate_room.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "amr/traffic/control_channel.hpp"
#include "child_process.hpp"

namespace amr {
namespace {

using namespace std::chrono_literals;
using test::ChildProcess;

int run(const std::string& command) {
  return std::system((command + " >/dev/null").c_str());
}

std::string amr_tool() {
  return AMR_TOOL;
}

std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> peer(int domain, const std::string& id, const std::string& mode,
                              const std::string& keystore, std::vector<std::string> extra = {}) {
  std::vector<std::string> argv{AMR_SECURE_PEER, "--domain", std::to_string(domain), "--id", id,
                                "--mode",        mode};
  if (!keystore.empty()) {
    argv.insert(argv.end(), {"--keystore", keystore});
  }
  argv.insert(argv.end(), extra.begin(), extra.end());
  return argv;
}

/// One site keystore (server, amr_a, amr_b, and amr_old whose certificate has expired) shared
/// by the tests of this binary; a second, foreign site (its own CAs) with a robot amr_x.
class SecureSite : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test_support::TempDir();
    site_ = (dir_->path() / "site").string();
    foreign_ = (dir_->path() / "foreign").string();
    const std::string k = amr_tool() + " keystore ";
    ASSERT_EQ(run(k + "init " + site_), 0);
    ASSERT_EQ(run(k + "add-server " + site_), 0);
    ASSERT_EQ(run(k + "add " + site_ + " amr_a"), 0);
    ASSERT_EQ(run(k + "add " + site_ + " amr_b"), 0);
    ASSERT_EQ(run(k + "add " + site_ + " amr_old --days -1"), 0);
    ASSERT_EQ(run(k + "init " + foreign_ + " --site Elsewhere"), 0);
    ASSERT_EQ(run(k + "add " + foreign_ + " amr_x"), 0);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  /// Starts a secure server on `domain` (YAML switch) with region "narrow" (x 4..6, y -1..1);
  /// its stdout and stderr are collected.
  std::unique_ptr<ChildProcess> start_server(int domain) {
    work_.write("regions.yaml",
                "- {id: narrow, polygon: [[4, -1], [6, -1], [6, 1], [4, 1]], margin: 0.5}\n");
    socket_ = (work_.path() / "ctl.sock").string();
    const auto yaml =
        work_.write("traffic.yaml", "comm: {domain_id: " + std::to_string(domain) +
                                        ", secure: true, keystore: " + site_ +
                                        "}\nregions: regions.yaml\ncontrol_socket: ctl.sock\n"
                                        "relay_rate_hz: 20\n");
    auto server = std::make_unique<ChildProcess>(std::vector<std::string>{
        "/bin/sh", "-c",
        std::string("exec '") + AMR_TRAFFIC_SERVER + "' --config '" + yaml.string() + "' 2>&1"});
    const auto deadline = std::chrono::steady_clock::now() + 15s;
    while (std::chrono::steady_clock::now() < deadline) {
      if (traffic::control_request(socket_, "status", 200ms).ok()) {
        return server;
      }
      std::this_thread::sleep_for(50ms);
    }
    ADD_FAILURE() << "server did not come up";
    return server;
  }
  std::string status() {
    auto r = traffic::control_request(socket_, "status", 2000ms);
    return r ? *r : "error " + r.error().message;
  }
  bool status_eventually(const std::string& needle, std::chrono::milliseconds timeout) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      if (status().find(needle) != std::string::npos) {
        return true;
      }
      std::this_thread::sleep_for(100ms);
    }
    return false;
  }
  static std::string joined(const ChildProcess& p) {
    std::string all;
    for (const auto& l : p.lines()) {
      all += l + "\n";
    }
    return all;
  }

  static test_support::TempDir* dir_;
  static std::string site_;
  static std::string foreign_;
  test_support::TempDir work_;
  std::string socket_;
};

test_support::TempDir* SecureSite::dir_ = nullptr;
std::string SecureSite::site_;
std::string SecureSite::foreign_;

TEST_F(SecureSite, KeystoreIsPrivateAndRerunningKeepsKeys) {
  const auto key = std::filesystem::path(site_) / "identities" / "amr_a" / "key.pem";
  struct stat st {};
  ASSERT_EQ(::stat(key.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600U);
  ASSERT_EQ(::stat((site_ + "/ca/identity_ca.key").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600U);
  const std::string key_before = slurp(key);
  const std::string ca_before = slurp(site_ + "/ca/identity_ca.pem");
  ASSERT_EQ(run(amr_tool() + " keystore init " + site_), 0);
  ASSERT_EQ(run(amr_tool() + " keystore add " + site_ + " amr_a"), 0);
  EXPECT_EQ(slurp(key), key_before);
  EXPECT_EQ(slurp(site_ + "/ca/identity_ca.pem"), ca_before);
  // The generated permissions name the robot's own topics only.
  const std::string perms =
      slurp(std::filesystem::path(site_) / "identities/amr_a/permissions.xml");
  EXPECT_NE(perms.find("<topic>rt/amr_a/pose</topic>"), std::string::npos) << perms;
  EXPECT_EQ(perms.find("rt/amr_b/pose"), std::string::npos) << perms;
  EXPECT_NE(perms.find("CN=amr_a,O=AMR Site"), std::string::npos) << perms;
  // Bad input: usage errors exit 2, a missing site 1.
  EXPECT_NE(run(amr_tool() + " keystore add " + site_ + " 9bad 2>/dev/null"), 0);
  EXPECT_NE(
      run(amr_tool() + " keystore add " + (dir_->path() / "none").string() + " amr_a 2>/dev/null"),
      0);
}

// amrd on a secure site, with the ROS 2 face on: every topic it writes or reads (pose, tickets,
// its operator side: status, plan, goal, scan; the ROS 2 face: costmaps, amcl_pose, odom, /tf,
// scan, goal_pose, initialpose, /tf_static) is in its permissions, so it starts, authenticates
// and gets the map from a secure server whose face is on too.
TEST_F(SecureSite, AmrdWithTheRos2FaceStartsAndAuthenticatesOnASecureSite) {
  constexpr int kDomain = 54;
  test_support::write_gate_room(work_);
  socket_ = (work_.path() / "ctl.sock").string();
  const std::string comm = "comm: {domain_id: " + std::to_string(kDomain) +
                           ", secure: true, keystore: " + site_ + ", ros2: {enabled: true}}\n";
  const auto traffic = work_.write(
      "traffic.yaml", comm + "map: room.yaml\nregions: regions.yaml\ncontrol_socket: ctl.sock\n");
  const auto robot = work_.write(
      "robot.yaml", comm +
                        "control: {lock_memory: false, rate_hz: 50, tpdo_miss_limit: 25}\n"
                        "amcl: {min_particles: 100, max_particles: 300}\n");
  ChildProcess server(std::vector<std::string>{
      "/bin/sh", "-c",
      std::string("exec '") + AMR_TRAFFIC_SERVER + "' --config '" + traffic.string() + "' 2>&1"});
  ChildProcess amrd(std::vector<std::string>{
      "/bin/sh", "-c",
      std::string("exec '") + AMR_AMRD + "' --config '" + robot.string() +
          "' --robot amr_a --can virtual --lidar topic --pose 1,1.5,0 --rt-priority 0 2>&1"});
  ASSERT_TRUE(amrd.wait_line("amrd: ready", 60s, true)) << joined(amrd) << joined(server);
  EXPECT_TRUE(status_eventually("amr_a_daemon", 10s)) << status();
  const std::string log = joined(amrd);
  EXPECT_EQ(log.find("cannot create"), std::string::npos) << log;
  EXPECT_EQ(log.find("not found in allow rule"), std::string::npos) << log;
  EXPECT_EQ(joined(server).find("not found in allow rule"), std::string::npos) << joined(server);
  EXPECT_EQ(amrd.signal_and_wait(SIGINT, 20s), 0) << joined(amrd);
  EXPECT_EQ(server.signal_and_wait(SIGINT, 10s), 0) << joined(server);
}

TEST_F(SecureSite, ParticipantWithoutCertificateDiscoversAndReceivesNothing) {
  constexpr int kDomain = 50;
  auto server = start_server(kDomain);
  ChildProcess robot(peer(kDomain, "amr_a", "listen", site_));
  ChildProcess intruder(peer(kDomain, "amr_n", "listen", ""));
  // The authenticated robot gets the transient-local regions and region state...
  ASSERT_TRUE(robot.wait_line("regions 1", 15s)) << joined(robot) << joined(*server);
  EXPECT_TRUE(status_eventually("robot=amr_a", 5s)) << status();
  // ...the participant without a certificate, started at the same time, nothing at all.
  std::this_thread::sleep_for(2s);
  EXPECT_TRUE(intruder.wait_line("started", 1s)) << joined(intruder);
  for (const auto& l : intruder.lines()) {
    EXPECT_EQ(l, "started") << "delivered to a participant without a certificate";
  }
  // The server saw it knock and logged the refusal.
  EXPECT_TRUE(status_eventually("amr_n  REJECTED", 5s)) << status();
  EXPECT_NE(joined(*server).find("rejected participant amr_n"), std::string::npos)
      << joined(*server);
}

TEST_F(SecureSite, RobotCannotPublishAnotherRobotsPoseNorReserveOrReleaseAsIt) {
  constexpr int kDomain = 51;
  auto server = start_server(kDomain);
  ChildProcess b(peer(kDomain, "amr_b", "reserve", site_, {"--region", "narrow"}));
  ASSERT_TRUE(b.wait_line("granted narrow", 15s)) << joined(b) << joined(*server);
  ASSERT_TRUE(status_eventually("narrow  holder=amr_b", 5s)) << status();
  ChildProcess a(
      peer(kDomain, "amr_a", "forge", site_, {"--region", "narrow", "--victim", "amr_b"}));
  ASSERT_TRUE(a.wait_line("forged tickets sent", 15s)) << joined(a);
  EXPECT_TRUE(a.wait_line("pose writer refused", 1s)) << joined(a);
  ASSERT_TRUE(a.wait_line("own ticket sent", 5s)) << joined(a);
  // A's own ticket is handled (it queues behind B): A was authenticated and heard.
  EXPECT_TRUE(status_eventually("queue=[amr_a]", 5s)) << status() << joined(*server);
  // The victim's id on A's own pose topic (sent once the server listens to it) is rejected.
  const auto deadline = std::chrono::steady_clock::now() + 8s;
  while (joined(*server).find("pose of \"amr_b\" on the topic of amr_a") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(100ms);
  }
  const std::string s = status();
  EXPECT_NE(s.find("narrow  holder=amr_b"), std::string::npos) << "B's grant untouched\n" << s;
  EXPECT_EQ(s.find("x=9"), std::string::npos) << "A's forged pose of B relayed\n" << s;
  const std::string log = joined(*server);
  EXPECT_NE(log.find("ticket of \"amr_b\" seq 1 written by identity \"/O=AMR Site/CN=amr_a\""),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("ticket of \"amr_b\" seq 2 written by identity"), std::string::npos) << log;
  EXPECT_NE(log.find("pose of \"amr_b\" on the topic of amr_a"), std::string::npos) << log;
  EXPECT_EQ(b.index_of("reply amr_b narrow released"), -1) << joined(b);
}

TEST_F(SecureSite, ForeignCaAndExpiredCertificatesAreRefused) {
  constexpr int kDomain = 52;
  auto server = start_server(kDomain);
  // Expired: Fast DDS refuses to create the participant at all.
  ChildProcess old(peer(kDomain, "amr_old", "listen", site_));
  EXPECT_TRUE(old.wait_line("participant refused:", 10s, true)) << joined(old);
  // Foreign CA: it runs, but our site never authenticates it.
  ChildProcess foreign(peer(kDomain, "amr_x", "listen", foreign_));
  ChildProcess robot(peer(kDomain, "amr_a", "listen", site_));
  ASSERT_TRUE(robot.wait_line("regions 1", 15s)) << joined(robot);
  std::this_thread::sleep_for(2s);
  for (const auto& l : foreign.lines()) {
    EXPECT_EQ(l, "started") << "delivered to a foreign-CA participant";
  }
  EXPECT_TRUE(status_eventually("amr_x  REJECTED: not authenticated", 8s))
      << status() << joined(*server);
  EXPECT_NE(status().find("Elsewhere"), std::string::npos) << status();
  EXPECT_EQ(status().find("robot=amr_x"), std::string::npos) << status();
  EXPECT_NE(joined(*server).find("rejected participant"), std::string::npos) << joined(*server);
}

}  // namespace
}  // namespace amr
