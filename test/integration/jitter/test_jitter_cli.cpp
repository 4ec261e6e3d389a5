#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "amr/test_support/run_command.hpp"

namespace {

std::string run(const std::string& command, int& status) {
  return amr::test_support::run_command(command, status);
}

bool have_cyclictest() {
  int status = 0;
  run("command -v cyclictest >/dev/null 2>&1", status);
  return status == 0;
}

TEST(JitterCli, PrintsTheDocumentedJsonWithTheCyclictestBaseline) {
  ASSERT_TRUE(have_cyclictest()) << "cyclictest (package rt-tests) is required: scripts/setup";
  int status = 0;
  const std::string out =
      run(std::string(AMR_TOOL) + " jitter --rate 200 --seconds 1 --json --baseline", status);
  ASSERT_EQ(status, 0) << out;
  const auto j = nlohmann::json::parse(out);
  EXPECT_EQ(j.at("rate_hz").get<double>(), 200.0);
  const auto cycles = j.at("cycles").get<std::uint64_t>();
  EXPECT_GE(cycles, 1U);
  EXPECT_LE(cycles, 201U);  // absolute deadlines never run more cycles than the time allows
  EXPECT_GE(j.at("overruns").get<std::uint64_t>(), 0U);
  const auto& e = j.at("period_error_us");
  EXPECT_LE(e.at("p50").get<double>(), e.at("p99").get<double>());
  EXPECT_LE(e.at("p99").get<double>(), e.at("p999").get<double>());
  EXPECT_LE(e.at("p999").get<double>(), e.at("max").get<double>() + 1.0);
  const auto& ct = j.at("cyclictest");
  ASSERT_GT(ct.at("p99_us").get<double>(), 0.0);
  EXPECT_NEAR(j.at("ratio_p99").get<double>(),
              e.at("p99").get<double>() / ct.at("p99_us").get<double>(), 1e-9);
}

TEST(JitterCli, RejectsBadOptionsWithAUsageError) {
  int status = 0;
  const std::string out = run(std::string(AMR_TOOL) + " jitter --rate 5000 2>&1", status);
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_NE(out.find("--rate: expected a number in [1, 1000]"), std::string::npos) << out;
  const std::string unknown = run(std::string(AMR_TOOL) + " jitter --speed 3 2>&1", status);
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_NE(unknown.find("unknown option --speed"), std::string::npos) << unknown;
}

}  // namespace
