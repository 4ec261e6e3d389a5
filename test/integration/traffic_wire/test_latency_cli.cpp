// `amr latency` end to end: a real amr-traffic-server process, real Fast DDS, the robot's real
// costmap; checks the JSON contract of DESIGN.md, the CSV and the histogram. Timings are only
// checked for sanity (ordering, a plausible floor), never against fixed numbers.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "amr/test_support/run_command.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "netns_main.hpp"

namespace {

std::string run(const std::string& command, int& status) {
  return amr::test_support::run_command(command, status);
}

// A stalled DDS path ends the tool with exit status 3 (its watchdog) and fails the test: the
// stall once seen under heavy load (two participants of one process deadlocked in Fast DDS,
// see docs/latency.md) is fixed, so a stall is a regression, not noise to retry.
std::string run_measurement(const std::string& command, int& status) {
  std::string out = run(command, status);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 3) {
    ADD_FAILURE() << "the measured DDS path stalled (watchdog):\n" << out;
  }
  return out;
}

std::string latency_command(const std::string& source, int count, int domain,
                            const std::string& extra = "") {
  return std::string(AMR_TOOL) + " latency --source " + source + " --count " +
         std::to_string(count) + " --domain " + std::to_string(domain) +
         " --interval-ms 5 --timeout 60 --server " + AMR_TRAFFIC_SERVER + " " + extra;
}

std::vector<double> read_csv(const std::filesystem::path& path, std::string& header) {
  std::ifstream in(path);
  std::getline(in, header);
  std::vector<double> values;
  for (std::string line; std::getline(in, line);) {
    values.push_back(std::stod(line));
  }
  return values;
}

bool is_png(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::array<char, 8> magic{};
  in.read(magic.data(), magic.size());
  return in && std::string(magic.data(), 4) == "\x89PNG";
}

void expect_contract(const nlohmann::json& j, const std::string& source, int count) {
  EXPECT_EQ(j.at("source").get<std::string>(), source);
  EXPECT_EQ(j.at("count").get<int>(), count);
  const double p50 = j.at("p50_ms").get<double>();
  const double p90 = j.at("p90_ms").get<double>();
  const double p99 = j.at("p99_ms").get<double>();
  const double max = j.at("max_ms").get<double>();
  EXPECT_GT(p50, 0.0);
  EXPECT_LE(p50, p90);
  EXPECT_LE(p90, p99);
  EXPECT_LE(p99, max);
  const auto& raw = j.at("raw_dds");
  const double raw_p50 = raw.at("p50_ms").get<double>();
  EXPECT_GT(raw_p50, 0.0);
  EXPECT_LE(raw_p50, raw.at("p99_ms").get<double>());
  EXPECT_LE(raw.at("p99_ms").get<double>(), raw.at("max_ms").get<double>());
  // The floor lies below the end-to-end path, which contains at least one such hop plus the
  // costmap composition. Generous: a loaded machine may stretch either.
  EXPECT_LE(raw_p50, 2.0 * p50 + 1.0) << j.dump();
  EXPECT_EQ(j.at("received").get<int>(), count) << "every update reached the snapshot";
  EXPECT_EQ(j.at("lost").get<int>(), 0);
}

TEST(LatencyCli, PosePathThroughTheServerRelayPrintsTheContractCsvAndHistogram) {
  amr::test_support::TempDir dir;
  const auto csv = dir.path() / "pose.csv";
  const auto png = dir.path() / "pose.png";
  int status = 0;
  const std::string out =
      run_measurement(latency_command("pose", 30, 40,
                                      "--json --relay-rate 50 --csv " + csv.string() +
                                          " --histogram " + png.string()),
                      status);
  ASSERT_EQ(status, 0) << out;
  const auto j = nlohmann::json::parse(out);
  expect_contract(j, "pose", 30);
  EXPECT_EQ(j.at("dds_hops").get<int>(), 2);
  EXPECT_EQ(j.at("relay_rate_hz").get<double>(), 50.0);
  EXPECT_EQ(j.at("relay_max_rate_hz").get<double>(), 0.0) << "each pose relayed at once";
  std::string header;
  const auto samples = read_csv(csv, header);
  EXPECT_EQ(header, "end_to_end_ms");
  ASSERT_EQ(samples.size(), 30U);
  double max = 0.0;
  for (const double v : samples) {
    EXPECT_GT(v, 0.0);
    max = std::max(max, v);
  }
  EXPECT_NEAR(max, j.at("max_ms").get<double>(), 1e-3) << "the CSV holds the same samples";
  EXPECT_TRUE(is_png(png));
}

TEST(LatencyCli, ProhibitionMaskPathAfterReload) {
  amr::test_support::TempDir dir;
  int status = 0;
  const std::string out = run_measurement(
      latency_command("mask", 15, 41, "--json --out " + dir.path().string()), status);
  ASSERT_EQ(status, 0) << out;
  const auto j = nlohmann::json::parse(out);
  expect_contract(j, "mask", 15);
  EXPECT_EQ(j.at("payload_bytes").get<int>(), 200 * 200);
  std::string header;
  EXPECT_EQ(read_csv(dir.path() / "latency_mask.csv", header).size(), 15U);
  EXPECT_TRUE(is_png(dir.path() / "latency_mask.png"));
}

TEST(LatencyCli, LaneMaskPath) {
  int status = 0;
  const std::string out = run_measurement(latency_command("lane", 15, 42, "--json"), status);
  ASSERT_EQ(status, 0) << out;
  const auto j = nlohmann::json::parse(out);
  expect_contract(j, "lane", 15);
  EXPECT_EQ(j.at("payload_bytes").get<int>(), 2 * 200 * 200);
}

// The server's granting /ticket_reply -> the robot's region client -> region filter layer ->
// master snapshot (the granted region turns from lethal to free).
TEST(LatencyCli, GrantPathFromTicketReplyToTheRegionFilterLayer) {
  amr::test_support::TempDir dir;
  int status = 0;
  const std::string out = run_measurement(
      latency_command("grant", 30, 120, "--json --out " + dir.path().string()), status);
  ASSERT_EQ(status, 0) << out;
  const auto j = nlohmann::json::parse(out);
  expect_contract(j, "grant", 30);
  EXPECT_EQ(j.at("dds_hops").get<int>(), 1);
  EXPECT_EQ(j.at("payload_bytes").get<int>(), 96);
  std::string header;
  const auto samples = read_csv(dir.path() / "latency_grant.csv", header);
  EXPECT_EQ(header, "end_to_end_ms");
  ASSERT_EQ(samples.size(), 30U);
  for (const double v : samples) {
    EXPECT_GT(v, 0.0);
    EXPECT_LE(v, j.at("max_ms").get<double>() + 1e-3) << "the CSV rounds to 6 digits";
  }
  EXPECT_TRUE(is_png(dir.path() / "latency_grant.png"));
}

// With the relay capped (relay_max_rate_hz), poses faster than the cap are coalesced by the
// server's timer: every update must still arrive.
TEST(LatencyCli, PosePathWithARelayCapDeliversEveryUpdate) {
  int status = 0;
  const std::string out =
      run_measurement(latency_command("pose", 12, 121, "--json --relay-cap 20"), status);
  ASSERT_EQ(status, 0) << out;
  const auto j = nlohmann::json::parse(out);
  expect_contract(j, "pose", 12);
  EXPECT_EQ(j.at("relay_max_rate_hz").get<double>(), 20.0);
}

// --robot amrd: the receiving robot is a real amrd process (emulated wheels, no lidar) and its
// snapshots are seen through its --costmap-probe lines; the pose crosses the relay, the grant
// comes after another robot hands the region back.
TEST(LatencyCli, PoseAndGrantPathsIntoARealAmrd) {
  const std::string amrd = std::string(" --robot amrd --amrd ") + AMR_AMRD;
  int status = 0;
  std::string out = run_measurement(latency_command("pose", 12, 122, "--json" + amrd), status);
  ASSERT_EQ(status, 0) << out;
  auto j = nlohmann::json::parse(out);
  expect_contract(j, "pose", 12);
  EXPECT_EQ(j.at("robot").get<std::string>(), "amrd");
  EXPECT_EQ(j.at("dds_hops").get<int>(), 2);
  EXPECT_FALSE(j.contains("stages")) << "amrd's listener is not observed from outside";

  out = run_measurement(latency_command("grant", 12, 123, "--json" + amrd), status);
  ASSERT_EQ(status, 0) << out;
  j = nlohmann::json::parse(out);
  expect_contract(j, "grant", 12);
  EXPECT_EQ(j.at("robot").get<std::string>(), "amrd");
}

TEST(LatencyCli, RejectsBadOptionsWithAUsageError) {
  int status = 0;
  std::string out = run(std::string(AMR_TOOL) + " latency --source warp 2>&1", status);
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_NE(out.find("--source: expected pose, mask, lane or grant, got \"warp\""),
            std::string::npos)
      << out;
  out = run(std::string(AMR_TOOL) + " latency --source grant --relay-cap -1 2>&1", status);
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_NE(out.find("--relay-cap: expected 0 (no cap) .. 10000"), std::string::npos) << out;
  out = run(std::string(AMR_TOOL) + " latency --source pose --count 0 2>&1", status);
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_NE(out.find("--count: expected 1..1000000"), std::string::npos) << out;
  out =
      run(std::string(AMR_TOOL) + " latency --source pose --server /nonexistent/srv 2>&1", status);
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_NE(out.find("/nonexistent/srv does not exist"), std::string::npos) << out;
  out = run(std::string(AMR_TOOL) + " latency --source pose --robot ghost 2>&1", status);
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_NE(out.find("--robot: expected inline or amrd, got \"ghost\""), std::string::npos) << out;
}

}  // namespace

int main(int argc, char** argv) {
  return amr::test::run_tests_in_netns(argc, argv);
}
