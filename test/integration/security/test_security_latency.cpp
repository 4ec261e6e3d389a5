// The cost of DDS Security on the raw Fast DDS floor (comm's measure_raw_dds_latency): the same
// probe, same sizes and QoS, without and with security, in one run. Prints one JSON line per
// topic (and writes them to $AMR_SECURITY_LATENCY_OUT when set). No timing is asserted (that is
// a benchmark's job); it fails when the secure probe cannot be set up or loses most samples.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "amr/comm/raw_latency.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace amr {
namespace {

constexpr std::size_t kCount = 150;

struct Case {
  comm::Topic topic;
  const char* name;
  std::size_t bytes;
};

std::string stats_json(const comm::LatencyStats& s) {
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "{\"count\": %zu, \"p50_ms\": %.3f, \"p90_ms\": %.3f, \"p99_ms\": %.3f, "
                "\"max_ms\": %.3f}",
                s.count, s.p50_ms, s.p90_ms, s.p99_ms, s.max_ms);
  return buf;
}

TEST(SecurityLatency, RawDdsWithAndWithoutSecuritySameRun) {
  test_support::TempDir dir;
  const std::string ks = (dir.path() / "keystore").string();
  ASSERT_EQ(std::system((std::string(AMR_TOOL) + " keystore init " + ks + " >/dev/null").c_str()),
            0);
  ASSERT_EQ(
      std::system((std::string(AMR_TOOL) + " keystore add-server " + ks + " >/dev/null").c_str()),
      0);
  const Case cases[] = {{comm::Topic::pose, "pose", 64},
                        {comm::Topic::ticket, "ticket", 64},
                        {comm::Topic::prohibition_mask, "mask_200x200", 200 * 200}};
  std::string out;
  for (const auto& c : cases) {
    config::CommConfig plain;
    plain.domain_id = 53;
    config::CommConfig secure = plain;
    secure.domain_id = 54;
    secure.secure = true;
    secure.keystore = ks;
    const auto interval = std::chrono::microseconds(c.bytes > 1000 ? 3000 : 1000);
    const auto a = comm::measure_raw_dds_latency(plain, c.topic, c.bytes, kCount, interval);
    ASSERT_TRUE(a.ok()) << a.error().message;
    const auto b = comm::measure_raw_dds_latency(secure, c.topic, c.bytes, kCount, interval);
    ASSERT_TRUE(b.ok()) << b.error().message;
    // The masks are keep-last 1: a 40 kB sample encrypted under ASan can take longer than the
    // 3 ms write interval, and then the next one replaces it by design (CI saw 132 of 150).
    // What must not happen is a probe that mostly does not get through.
    EXPECT_GE(a->count, kCount / 2) << "plain probe lost most samples";
    EXPECT_GE(b->count, kCount / 2) << "secure probe lost most samples";
    const std::string line =
        std::string("{\"topic\": \"") + c.name + "\", \"bytes\": " + std::to_string(c.bytes) +
        ", \"plain\": " + stats_json(*a) + ", \"secure\": " + stats_json(*b) + "}";
    std::printf("%s\n", line.c_str());
    out += line + "\n";
  }
  if (const char* path = std::getenv("AMR_SECURITY_LATENCY_OUT"); path != nullptr) {
    std::ofstream(path) << out;
  }
}

}  // namespace
}  // namespace amr
