#include <gtest/gtest.h>

#include <thread>

#include "amr/config/config_error.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "amr/traffic/control_channel.hpp"
#include "amr/traffic/fleet_relay.hpp"
#include "amr/traffic/map_distribution.hpp"
#include "amr/traffic/traffic_config.hpp"

namespace amr::traffic {
namespace {

TEST(TrafficConfig, LoadsAndResolvesPathsRelativeToTheFile) {
  test_support::TempDir dir;
  const auto path = dir.write("traffic.yaml",
                              "comm: {domain_id: 7}\nregions: maps/regions.yaml\n"
                              "journal: /var/tmp/j\nrobots: [amr_a, amr_b]\n"
                              "arbiter: {ageing_per_s: 0.5}\nrelay_rate_hz: 5\n"
                              "relay_on_pose: false\nrelay_max_rate_hz: 40\nrelay_radius_m: 12\n"
                              "region_state_max_rate_hz: 5\nticket_reply_per_robot: true\n"
                              "nice: -10\n");
  const auto c = load_traffic_config(path);
  EXPECT_EQ(c.comm.domain_id, 7);
  EXPECT_EQ(c.regions, dir.path() / "maps/regions.yaml");
  EXPECT_EQ(c.journal, "/var/tmp/j");
  EXPECT_TRUE(c.map.empty());
  EXPECT_EQ(c.robots, (std::vector<std::string>{"amr_a", "amr_b"}));
  EXPECT_DOUBLE_EQ(c.arbiter.ageing_per_s, 0.5);
  EXPECT_DOUBLE_EQ(c.relay_rate_hz, 5.0);
  EXPECT_FALSE(c.relay_on_pose);
  EXPECT_DOUBLE_EQ(c.relay_max_rate_hz, 40.0);
  EXPECT_DOUBLE_EQ(c.relay_radius_m, 12.0);
  EXPECT_DOUBLE_EQ(c.region_state_max_rate_hz, 5.0);
  EXPECT_TRUE(c.ticket_reply_per_robot);
  EXPECT_EQ(c.nice, -10);
  EXPECT_FALSE(c.control_socket.empty());
}

TEST(TrafficConfig, ProblemsNameKeyAndValue) {
  test_support::TempDir dir;
  const auto path = dir.write("traffic.yaml",
                              "comm: {domain_id: 999}\nrelay_rate_hz: -1\nrobots: [\"bad id\"]\n"
                              "colour: blue\nrelay_max_rate_hz: -5\nregion_state_max_rate_hz: -1\n"
                              "nice: -21\nticket_reply_per_robot: maybe\n");
  try {
    (void)load_traffic_config(path);
    FAIL() << "expected a ConfigError";
  } catch (const config::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("comm.domain_id"), std::string::npos) << what;
    EXPECT_NE(what.find("relay_rate_hz"), std::string::npos) << what;
    EXPECT_NE(what.find("relay_max_rate_hz"), std::string::npos) << what;
    EXPECT_NE(what.find("region_state_max_rate_hz"), std::string::npos) << what;
    EXPECT_NE(what.find("bad id"), std::string::npos) << what;
    EXPECT_NE(what.find("nice"), std::string::npos) << what;
    EXPECT_NE(what.find("ticket_reply_per_robot"), std::string::npos) << what;
    EXPECT_NE(what.find("colour"), std::string::npos) << what;
  }
}

TEST(TrafficConfig, Ros2FaceAtTheRootAndNoRobotPlaceholder) {
  test_support::TempDir dir;
  const auto c = load_traffic_config(
      dir.write("traffic.yaml", "comm:\n  ros2: {enabled: true}\nmap: m.yaml\n"));
  EXPECT_TRUE(c.comm.ros2.enabled);
  EXPECT_EQ(c.comm.ros2.ros_namespace, "") << "the server's ROS 2 topics sit at the root";
  EXPECT_EQ(TrafficConfig{}.comm.ros2.ros_namespace, "");
  try {
    (void)load_traffic_config(
        dir.write("traffic.yaml", "comm:\n  ros2: {namespace: \"/{robot}\"}\nmap: m.yaml\n"));
    ADD_FAILURE() << "{robot} accepted on the server";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("comm.ros2.namespace: expected no {robot} here"),
              std::string::npos)
        << e.what();
  }
}

TEST(TrafficConfig, ShippedDefaultLoads) {
  const auto c = load_traffic_config(test_support::source_dir() / "config/traffic.yaml");
  EXPECT_EQ(c.comm.transport, "local");
  EXPECT_TRUE(c.relay_on_pose) << "each pose relayed at once by default";
  EXPECT_DOUBLE_EQ(c.relay_max_rate_hz, 0.0);
  EXPECT_DOUBLE_EQ(c.relay_radius_m, 0.0);
  EXPECT_DOUBLE_EQ(c.region_state_max_rate_hz, 0.0) << "every change at once by default";
  EXPECT_FALSE(c.ticket_reply_per_robot) << "every reply on /ticket_reply by default";
  EXPECT_EQ(c.nice, 0);
  // The file shows the restart keys with the compiled-in defaults.
  const TrafficConfig defaults;
  EXPECT_DOUBLE_EQ(c.arbiter.restart_grace_s, defaults.arbiter.restart_grace_s);
  EXPECT_DOUBLE_EQ(c.arbiter.max_waited_s, defaults.arbiter.max_waited_s);
}

TEST(FleetRelay, KeepsLostRobotsMarkedAndIgnoresOlderPoses) {
  FleetRelay relay;
  relay.on_liveliness("amr_a", true);
  EXPECT_TRUE(relay.fleet().empty()) << "listed once it reported a pose";
  relay.on_pose({"amr_a", {1, 2, 0}, {}, 0.3, 100, true, true});
  relay.on_pose({"amr_a", {9, 9, 0}, {}, 0.3, 50, true, true});  // older: ignored
  ASSERT_EQ(relay.fleet().size(), 1U);
  EXPECT_DOUBLE_EQ(relay.fleet()[0].pose.x, 1.0);
  relay.on_liveliness("amr_a", false);
  ASSERT_EQ(relay.fleet().size(), 1U);
  EXPECT_FALSE(relay.fleet()[0].alive);
  relay.on_pose({"amr_a", {1.5, 2, 0}, {}, 0.3, 200, true, true});
  EXPECT_TRUE(relay.fleet()[0].alive);
}

core::Grid<std::uint8_t> grid(std::uint8_t fill) {
  core::GridGeometry g;
  g.width = 3;
  g.height = 2;
  return core::Grid<std::uint8_t>(g, fill);
}

TEST(MapDistribution, NewContentGetsANewVersionAndBadFilesKeepThePrevious) {
  std::uint8_t fill = 1;
  bool fail = false;
  MapSources s;
  s.grid8 = [&](const std::filesystem::path&) -> core::Result<core::Grid<std::uint8_t>> {
    if (fail) {
      return core::make_error(core::ErrorCode::parse_error, "bad PGM header");
    }
    return grid(fill);
  };
  MapDistribution d({"m.yaml", "", "", ""}, s);
  auto c = d.reload();
  EXPECT_TRUE(c.map);
  EXPECT_EQ(d.map().version, 1U);
  c = d.reload();
  EXPECT_FALSE(c.any()) << "unchanged content is not republished";
  fill = 2;
  c = d.reload();
  EXPECT_TRUE(c.map);
  EXPECT_EQ(d.map().version, 2U);
  fail = true;
  c = d.reload();
  EXPECT_FALSE(c.map);
  ASSERT_EQ(c.errors.size(), 1U);
  EXPECT_NE(c.errors[0].find("m.yaml"), std::string::npos);
  EXPECT_NE(c.errors[0].find("bad PGM header"), std::string::npos);
  EXPECT_NE(c.errors[0].find("version 2 stays"), std::string::npos);
  EXPECT_EQ(d.map().version, 2U);
  EXPECT_EQ(d.map().value[0], 2);
}

TEST(MapDistribution, FileWithoutALoaderIsReported) {
  MapDistribution d({"", "", "lanes.yaml", ""}, MapSources{});
  const auto c = d.reload();
  ASSERT_EQ(c.errors.size(), 1U);
  EXPECT_NE(c.errors[0].find("lanes.yaml"), std::string::npos);
}

TEST(ControlChannel, RequestAndReply) {
  test_support::TempDir dir;
  auto server = ControlServer::open(dir.path() / "ctl.sock");
  ASSERT_TRUE(server.ok()) << server.error().message;
  std::string seen;
  std::thread t([&] {
    server->poll(std::chrono::milliseconds(3000), [&](const std::string& r) {
      seen = r;
      return std::string("ok pong\n");
    });
  });
  const auto reply = control_request(dir.path() / "ctl.sock", "status", std::chrono::seconds(3));
  t.join();
  ASSERT_TRUE(reply.ok()) << reply.error().message;
  EXPECT_EQ(*reply, "ok pong\n");
  EXPECT_EQ(seen, "status");
  const auto none = control_request(dir.path() / "nobody.sock", "status", std::chrono::seconds(1));
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().code, core::ErrorCode::io_error);
}

}  // namespace
}  // namespace amr::traffic
