// `amr fleet-load` end to end: a real amr-traffic-server process and emulated robots, each a
// Fast DDS participant; checks the "Fleet load" JSON of DESIGN.md, the sweep and its plot, and
// that bad options are refused with the option's name. Timings are checked for sanity only
// (ordering, everything answered), never against the targets: those are a benchmark
// (docs/scale.md).
#include <gtest/gtest.h>

#include <array>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "amr/test_support/run_command.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "netns_main.hpp"

namespace {

std::string fleet_load(const std::string& options, int& status) {
  return amr::test_support::run_command(std::string(AMR_TOOL) + " fleet-load --server " +
                                            AMR_TRAFFIC_SERVER + " " + options + " 2>&1",
                                        status);
}

nlohmann::json parse_json(const std::string& out) {
  const auto start = out.find_first_of("[{");
  EXPECT_NE(start, std::string::npos) << out;
  return nlohmann::json::parse(out.substr(start == std::string::npos ? 0 : start));
}

void expect_sane_run(const nlohmann::json& j, int robots, const std::string& profile) {
  SCOPED_TRACE(j.dump());
  EXPECT_EQ(j.at("robots").get<int>(), robots);
  EXPECT_EQ(j.at("profile").get<std::string>(), profile);
  EXPECT_DOUBLE_EQ(j.at("rate_hz").get<double>(), 10.0);
  EXPECT_GT(j.at("seconds").get<double>(), 0.0);
  const auto& rtt = j.at("ticket_rtt_ms");
  EXPECT_GT(rtt.at("p50").get<double>(), 0.0);
  EXPECT_GE(rtt.at("p99").get<double>(), rtt.at("p50").get<double>());
  EXPECT_GE(rtt.at("max").get<double>(), rtt.at("p99").get<double>());
  // The way out is part of the round trip.
  const auto& out = j.at("ticket_to_reply_write_ms");
  EXPECT_GT(out.at("p50").get<double>(), 0.0);
  EXPECT_LE(out.at("p50").get<double>(), rtt.at("p50").get<double>());
  const auto& relay = j.at("relay_ms");
  EXPECT_GT(relay.at("p50").get<double>(), 0.0);
  EXPECT_GE(relay.at("p99").get<double>(), relay.at("p50").get<double>());
  EXPECT_GE(j.at("server_cpu_percent").get<double>(), 0.0);
  EXPECT_GT(j.at("server_rss_mb").get<double>(), 1.0);
  // At least the fleet list: every robot's pose, ten times a second, to every robot.
  EXPECT_GT(j.at("bytes_per_s_per_robot").get<double>(), 10.0 * robots * 40.0);
  // The three topics a robot reads add up to the total; replies and region state flowed.
  const auto& by_topic = j.at("bytes_per_s_per_robot_by_topic");
  const double fleet = by_topic.at("fleet").get<double>();
  const double replies = by_topic.at("ticket_reply").get<double>();
  const double state = by_topic.at("region_state").get<double>();
  EXPECT_GT(replies, 0.0);
  EXPECT_GT(state, 0.0);
  EXPECT_GT(fleet, replies + state);
  EXPECT_NEAR(fleet + replies + state, j.at("bytes_per_s_per_robot").get<double>(), 1.0);
  EXPECT_GT(j.at("matched_s").get<double>(), 0.0);
  EXPECT_EQ(j.at("lost").get<int>(), 0);
  EXPECT_GT(j.at("tickets").at("sent").get<int>(), 0);
  EXPECT_EQ(j.at("tickets").at("unanswered").get<int>(), 0);
}

TEST(FleetLoadCli, TenRobotsGiveTheFleetLoadObjectWithNothingLost) {
  int status = 0;
  // 0.5 tickets per robot per second: enough tickets in 4 s for a p99, and robots of a group
  // share regions, so some requests queue.
  const std::string out =
      fleet_load("--robots 10 --seconds 4 --tickets-per-s 0.5 --json --domain 61", status);
  ASSERT_EQ(status, 0) << out;
  const auto j = parse_json(out);
  ASSERT_TRUE(j.is_object()) << out;
  expect_sane_run(j, 10, "local");
}

TEST(FleetLoadCli, ASweepOverCountsAndProfilesGivesOneRowEachAndAPlot) {
  amr::test_support::TempDir dir;
  const auto png = dir.path() / "sweep.png";
  int status = 0;
  const std::string out = fleet_load(
      "--robots 2,4 --profile local,discovery --seconds 2 --tickets-per-s 0.5 "
      "--json --domain 62 --plot " +
          png.string(),
      status);
  ASSERT_EQ(status, 0) << out;
  const auto j = parse_json(out);
  ASSERT_TRUE(j.is_array()) << out;
  ASSERT_EQ(j.size(), 4U);
  expect_sane_run(j[0], 2, "local");
  expect_sane_run(j[1], 4, "local");
  expect_sane_run(j[2], 2, "discovery");
  expect_sane_run(j[3], 4, "discovery");
  std::ifstream in(png, std::ios::binary);
  std::array<char, 4> magic{};
  in.read(magic.data(), magic.size());
  EXPECT_EQ(std::string(magic.data(), 4), "\x89PNG");
}

// relay_radius_m: each robot reads the robots near it at once and the whole fleet on the
// heartbeat (2 Hz here), so it receives far less than with the whole fleet at every pose; with
// ticket_reply_per_robot it reads its own replies only.
TEST(FleetLoadCli, ARelayRadiusCutsWhatEachRobotReceives) {
  int status = 0;
  std::string out = fleet_load("--robots 10 --seconds 2 --json --domain 63", status);
  ASSERT_EQ(status, 0) << out;
  const auto whole = parse_json(out);
  out = fleet_load(
      "--robots 10 --seconds 2 --json --domain 64 --relay-radius-m 4 --relay-rate-hz 2 "
      "--replies-per-robot",
      status);
  ASSERT_EQ(status, 0) << out;
  const auto near = parse_json(out);
  expect_sane_run(whole, 10, "local");
  EXPECT_EQ(near.at("relay_radius_m").get<double>(), 4.0);
  EXPECT_EQ(near.at("lost").get<int>(), 0) << near;
  EXPECT_GT(near.at("relay_ms").at("p50").get<double>(), 0.0);
  // A delta at every pose of each robot within 4 m (10 Hz each), not only the 2 Hz heartbeat.
  EXPECT_GT(near.at("fleet_lists_per_s_per_robot").get<double>(), 20.0) << near;
  EXPECT_TRUE(near.at("replies_per_robot").get<bool>());
  EXPECT_EQ(near.at("tickets").at("unanswered").get<int>(), 0) << near;
  // Its own replies only: a tenth of what a robot of ten reads on /ticket_reply (allowing for
  // fallbacks before a reader matched).
  EXPECT_LT(near.at("bytes_per_s_per_robot_by_topic").at("ticket_reply").get<double>(),
            0.5 * whole.at("bytes_per_s_per_robot_by_topic").at("ticket_reply").get<double>())
      << near << "\n"
      << whole;
  EXPECT_LT(near.at("bytes_per_s_per_robot").get<double>(),
            0.5 * whole.at("bytes_per_s_per_robot").get<double>())
      << near << "\n"
      << whole;
}

// A run the machine cannot hold stops with the figure, before the OOM killer picks a victim;
// in a sweep it is a row of its own. Here the floor is set above any machine's memory.
TEST(FleetLoadCli, ARunThatWouldExhaustMemoryStopsAndASweepKeepsItsRow) {
  int status = 0;
  const std::string out =
      fleet_load("--robots 2,3 --seconds 1 --min-available-mb 1000000000 --json", status);
  ASSERT_EQ(status, 0) << out;
  const auto j = parse_json(out.substr(out.find("\n[") == std::string::npos ? 0 : out.find("\n[")));
  ASSERT_TRUE(j.is_array()) << out;
  ASSERT_EQ(j.size(), 2U);
  for (const auto& row : j) {
    EXPECT_NE(row.at("error").get<std::string>().find("MemAvailable"), std::string::npos) << row;
  }
  EXPECT_EQ(j[1].at("robots").get<int>(), 3);
  const std::string alone =
      fleet_load("--robots 2 --seconds 1 --min-available-mb 1000000000", status);
  EXPECT_EQ(WEXITSTATUS(status), 1) << alone;
  EXPECT_NE(alone.find("MemAvailable"), std::string::npos) << alone;
}

TEST(FleetLoadCli, RefusesBadOptionsNamingThem) {
  int status = 0;
  std::string out = fleet_load("--robots 0", status);
  EXPECT_EQ(WEXITSTATUS(status), 2) << out;
  EXPECT_NE(out.find("--robots: expected counts 1..500"), std::string::npos) << out;
  out = fleet_load("--robots 3 --profile fast", status);
  EXPECT_EQ(WEXITSTATUS(status), 2) << out;
  EXPECT_NE(out.find("--profile: expected local or discovery, got \"fast\""), std::string::npos)
      << out;
  out = fleet_load("--robots 3 --rate-hz -1", status);
  EXPECT_EQ(WEXITSTATUS(status), 2) << out;
  EXPECT_NE(out.find("--rate-hz"), std::string::npos) << out;
  out = fleet_load("--robots 3 --pose-phase sideways", status);
  EXPECT_EQ(WEXITSTATUS(status), 2) << out;
  EXPECT_NE(out.find("--pose-phase: expected spread or burst, got \"sideways\""), std::string::npos)
      << out;
  out = fleet_load("--robots 3 --server-nice -30", status);
  EXPECT_EQ(WEXITSTATUS(status), 2) << out;
  EXPECT_NE(out.find("--server-nice: expected -20..19"), std::string::npos) << out;
}

}  // namespace

int main(int argc, char** argv) {
  return amr::test::run_tests_in_netns(argc, argv);
}
