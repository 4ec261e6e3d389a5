// HIL: driver and emulated wheel modules as separate processes over SocketCAN vcan0.
// Runs inside scripts/hil-vm (see CMakeLists.txt); fails, never skips, without vcan0.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "amr/firmware_if/canopen.hpp"
#include "amr/hal/socket_can_bus.hpp"
#include "amr/test_support/child_process.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace amr {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// The control rate of the HIL runs. A TCG-emulated VM on a shared 2-core host cannot sustain
// 100 Hz of SocketCAN traffic through four processes (an ASan build even less); 20 Hz keeps
// the period check meaningful there. The 100 Hz / 1 kHz cycle is covered on VirtualCanBus.
constexpr int kRateHz = 20;

fs::path amr_binary() {
  return fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "bin" / "amr";
}

using Process = test_support::ChildProcess;

bool wait_until(auto pred, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    if (pred())
      return true;
    ::usleep(10000);
  }
  return pred();
}

struct TraceFrame {
  double t;
  std::uint32_t id;
  std::string data;  // hex, upper case
};

// candump -L lines: "(1700000000.123456) vcan0 602#2B17100064000000". (No std::regex: GCC 12
// reports a false maybe-uninitialized inside it under -fsanitize=address.)
std::vector<TraceFrame> read_candump_log(const fs::path& file) {
  std::vector<TraceFrame> out;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string stamp, iface, frame;
    if (!(words >> stamp >> iface >> frame) || stamp.size() < 3 || stamp.front() != '(')
      continue;
    const auto hash = frame.find('#');
    if (hash == std::string::npos || hash == 0)
      continue;
    std::string data = frame.substr(hash + 1);
    std::transform(data.begin(), data.end(), data.begin(), ::toupper);
    out.push_back({std::stod(stamp.substr(1)),
                   static_cast<std::uint32_t>(std::stoul(frame.substr(0, hash), nullptr, 16)),
                   data});
  }
  return out;
}

/// The velocity `amr can drive` printed last for `node` ("node 1: operation enabled v=300").
std::optional<int> printed_velocity(const std::string& line, int node) {
  const std::string key = "node " + std::to_string(node) + ": operation enabled v=";
  const auto at = line.find(key);
  if (at == std::string::npos)
    return std::nullopt;
  return std::stoi(line.substr(at + key.size()));
}

class HilCan : public ::testing::Test {
 protected:
  void SetUp() override {
    auto bus = hal::SocketCanBus::open("vcan0");
    ASSERT_TRUE(bus.ok()) << "vcan0 is not usable here (" << bus.error().message
                          << "); run this test through scripts/hil-vm, as ctest does";
    probe_ = std::move(bus.value());
    ASSERT_TRUE(fs::exists(amr_binary())) << amr_binary();
  }

  std::unique_ptr<Process> start_emulator(int node) {
    auto p = std::make_unique<Process>(
        std::vector<std::string>{amr_binary(), "wheel-emu", "--iface", "vcan0", "--node",
                                 std::to_string(node), "--rt-priority", "60"},
        dir_.path() / ("emu" + std::to_string(node) + ".log"));
    EXPECT_TRUE(p->started());
    EXPECT_TRUE(wait_until([&] { return p->output().find("nmt=") != std::string::npos; }, 30s))
        << "emulator " << node << " did not start: " << p->output();
    return p;
  }

  test_support::TempDir dir_;
  std::unique_ptr<hal::SocketCanBus> probe_;
};

TEST_F(HilCan, BootDriveAndTraceOverVcan) {
  // One run = fresh emulators, candump, `amr can dump` and the master. A run the master ends
  // with status 1 (a module stopped itself: on a starved TCG VM a stall longer than the 300 ms
  // heartbeat consumer time does that) is repeated, at most 3 runs; every check below is on
  // the first clean run's trace, nothing is relaxed.
  std::unique_ptr<Process> candump, dump, emu1, emu2;
  std::string out;
  int rc = -1;
  for (int attempt = 1; attempt <= 3 && rc != 0; ++attempt) {
    candump = std::make_unique<Process>(std::vector<std::string>{"candump", "-L", "vcan0"},
                                        dir_.path() / "trace.log");
    ASSERT_TRUE(candump->started());
    emu1 = start_emulator(1);
    emu2 = start_emulator(2);
    dump = std::make_unique<Process>(std::vector<std::string>{amr_binary(), "can", "--iface",
                                                              "vcan0", "dump", "--seconds", "60"},
                                     dir_.path() / "dump.log");
    ASSERT_TRUE(wait_until(
        [&] { return dump->output().find("listening on vcan0") != std::string::npos; }, 30s))
        << dump->output();
    ::usleep(300000);
    Process master(
        {amr_binary(), "can", "--iface", "vcan0", "drive", "--nodes", "1,2", "--rpm", "300",
         "--seconds", "3", "--rate", std::to_string(kRateHz), "--rt-priority", "70"},
        dir_.path() / "master.log");
    rc = master.wait_for(120s);
    out = master.output();
    std::printf("--- amr can drive (run %d) ---\n%s", attempt, out.c_str());
    ::usleep(200000);
    candump->signal(SIGINT);
    dump->signal(SIGINT);
    emu1->signal(SIGTERM);
    emu2->signal(SIGTERM);
    EXPECT_EQ(emu1->wait_for(10s), 0);
    EXPECT_EQ(emu2->wait_for(10s), 0);
    (void)candump->wait_for(10s);
    (void)dump->wait_for(10s);
  }
  ASSERT_EQ(rc, 0) << out;

  // The driver read the commanded speed back from both modules.
  const auto last = out.substr(out.rfind("t="));
  const auto v1 = printed_velocity(last, 1);
  const auto v2 = printed_velocity(last, 2);
  ASSERT_TRUE(v1 && v2) << last;
  EXPECT_NEAR(*v1, 300, 3);
  EXPECT_NEAR(*v2, 300, 3);

  const auto trace = read_candump_log(dir_.path() / "trace.log");
  ASSERT_GT(trace.size(), 200u);
  for (int node : {1, 2}) {
    SCOPED_TRACE("node " + std::to_string(node));
    const std::string n = std::to_string(node);
    const std::uint32_t sdo_rx = 0x600u + static_cast<std::uint32_t>(node);
    auto index_of = [&](std::uint32_t id, const std::string& data, std::size_t from = 0) {
      for (std::size_t i = from; i < trace.size(); ++i) {
        if (trace[i].id == id && trace[i].data == data)
          return static_cast<long>(i);
      }
      return -1L;
    };
    const long reset = index_of(0x000, "820" + n);
    ASSERT_GE(reset, 0) << "NMT reset communication";
    // Hand-checked SDO set-up frames, each acknowledged (0x580+n 60 ...).
    const char* writes[] = {"2B17100064000000", "231610012C017F00", "2F60600003000000",
                            "23836000D0070000", "23846000B80B0000", "2B07600003000000",
                            "2F001A0002000000", "23001A0110004160"};
    long last_sdo = reset;
    for (const char* w : writes) {
      const long at = index_of(sdo_rx, w, static_cast<std::size_t>(reset));
      EXPECT_GT(at, reset) << "SDO write " << w;
      last_sdo = std::max(last_sdo, at);
    }
    std::set<std::string> requests;  // distinct writes: a retried one (slow VM) counts once
    int acks = 0;
    for (const auto& f : trace) {
      if (f.id == sdo_rx && f.data.rfind("2", 0) == 0)
        requests.insert(f.data);
      if (f.id == 0x580u + static_cast<std::uint32_t>(node) && f.data.rfind("60", 0) == 0)
        ++acks;
    }
    EXPECT_EQ(requests.size(), 27u);
    EXPECT_GE(acks, 27);
    const long start = index_of(0x000, "010" + n);
    EXPECT_GT(start, last_sdo) << "NMT start after the SDO set-up";
    std::vector<std::string> cws;
    for (const auto& f : trace) {
      if (f.id == 0x200u + static_cast<std::uint32_t>(node) && f.data.size() >= 4 &&
          (cws.empty() || cws.back() != f.data.substr(0, 4))) {
        cws.push_back(f.data.substr(0, 4));
      }
    }
    ASSERT_GE(cws.size(), 3u);
    EXPECT_EQ(cws[0], "0600");
    EXPECT_EQ(cws[1], "0700");
    EXPECT_EQ(cws[2], "0F00");
  }
  // SYNC at the configured period.
  std::vector<double> periods;
  double prev = -1;
  for (const auto& f : trace) {
    if (f.id != 0x080)
      continue;
    if (prev >= 0)
      periods.push_back(f.t - prev);
    prev = f.t;
  }
  ASSERT_GT(periods.size(), static_cast<std::size_t>(3 * kRateHz / 2));
  std::sort(periods.begin(), periods.end());
  const double median = periods[periods.size() / 2];
  std::printf("SYNC: %zu periods, median %.3f ms, p90 %.3f ms, max %.3f ms\n", periods.size(),
              median * 1e3, periods[periods.size() * 9 / 10] * 1e3, periods.back() * 1e3);
  EXPECT_NEAR(median, 1.0 / kRateHz, 0.15 / kRateHz);

  // `amr can dump` decoded the same traffic in words.
  const std::string words = dump->output();
  EXPECT_NE(words.find("NMT reset communication node 1"), std::string::npos);
  EXPECT_NE(words.find("SDO request node 2: download 0x1017:00 = 100 (2 bytes)"),
            std::string::npos);
  EXPECT_NE(words.find("NMT start node 2"), std::string::npos);
  EXPECT_NE(words.find("controlword 0x000F (enable operation), target velocity 300"),
            std::string::npos);
  EXPECT_NE(words.find("TPDO1 node 1: statusword"), std::string::npos);
  EXPECT_NE(words.find("heartbeat node 1: operational"), std::string::npos);
}

TEST_F(HilCan, KilledMasterWheelsStopWithinThreeHeartbeatPeriods) {
  auto emu1 = start_emulator(1);
  auto emu2 = start_emulator(2);
  // Heartbeat 100 ms; the modules' consumer time 150 ms (1.5 periods, common CANopen practice)
  // leaves the quick-stop ramp (~80 ms from 200 rpm) within the 3-period (300 ms) budget.
  // The precondition (both wheels turning under a live master) is retried up to 3 times: on
  // a starved TCG VM a stall longer than the 150 ms RPDO deadline quick-stops the modules
  // before they move. The property under test (stop after the kill) is never retried.
  std::unique_ptr<Process> master;
  std::int32_t velocity[3] = {0, 0, 0};
  hal::CanFrame f;
  bool moving = false;
  for (int attempt = 1; attempt <= 3 && !moving; ++attempt) {
    master = std::make_unique<Process>(
        std::vector<std::string>{amr_binary(), "can", "--iface", "vcan0", "drive", "--nodes", "1,2",
                                 "--rpm", "200", "--seconds", "120", "--heartbeat-ms", "100",
                                 "--consumer-ms", "150", "--rt-priority", "70", "--rate", "50"},
        dir_.path() / ("master" + std::to_string(attempt) + ".log"));
    velocity[1] = velocity[2] = 0;
    moving = wait_until(
                 [&] {
                   while (probe_->receive(f, core::Nanoseconds{0}) == hal::ReceiveStatus::frame) {
                     if ((f.id == 0x281 || f.id == 0x282) && f.dlc == 4) {
                       velocity[f.id - 0x280] =
                           static_cast<std::int32_t>(static_cast<std::uint32_t>(f.data[0]) |
                                                     (static_cast<std::uint32_t>(f.data[1]) << 8) |
                                                     (static_cast<std::uint32_t>(f.data[2]) << 16) |
                                                     (static_cast<std::uint32_t>(f.data[3]) << 24));
                     }
                   }
                   return (velocity[1] >= 195 && velocity[2] >= 195) || master->wait_for(0ms) >= 0;
                 },
                 60s) &&
             master->wait_for(0ms) < 0;
    if (!moving) {
      std::printf("attempt %d: the wheels did not reach 200 rpm under the master:\n%s\n", attempt,
                  master->output().c_str());
      master->signal(SIGKILL);
      (void)master->wait_for(10s);
    }
  }
  ASSERT_TRUE(moving) << emu1->output();
  master->signal(SIGKILL);
  core::SteadyClock clock;
  const auto killed = clock.now();
  ASSERT_EQ(master->wait_for(10s), 128 + SIGKILL);
  bool emcy[3] = {false, false, false};
  velocity[1] = velocity[2] = 1;
  core::Nanoseconds stopped_at{0};
  // Probe with SYNC (no heartbeat: the modules still miss their master) and read TPDO2.
  while (clock.now() - killed < 2s) {
    (void)probe_->send(firmware_if::canopen::encode_sync());
    const auto until = clock.now() + 10ms;
    while (clock.now() < until) {
      if (probe_->receive(f, until - clock.now()) != hal::ReceiveStatus::frame)
        continue;
      if ((f.id == 0x281 || f.id == 0x282) && f.dlc == 4) {
        velocity[f.id - 0x280] = static_cast<std::int32_t>(f.data[0] | (f.data[1] << 8) |
                                                           (f.data[2] << 16) | (f.data[3] << 24));
      }
      if ((f.id == 0x081 || f.id == 0x082) && f.dlc == 8 && f.data[0] == 0x30 &&
          f.data[1] == 0x81) {
        emcy[f.id - 0x080] = true;
      }
    }
    if (velocity[1] == 0 && velocity[2] == 0) {
      stopped_at = f.timestamp;
      break;
    }
  }
  ASSERT_EQ(velocity[1], 0);
  ASSERT_EQ(velocity[2], 0);
  const double stop_ms = core::to_seconds(stopped_at - killed) * 1e3;
  std::printf("master killed: both wheels at 0 rpm after %.1f ms (budget 300 ms)\n", stop_ms);
  EXPECT_LE(stop_ms, 300.0);
  EXPECT_TRUE(emcy[1]) << "EMCY 0x8130 (heartbeat error) from node 1";
  EXPECT_TRUE(emcy[2]) << "EMCY 0x8130 (heartbeat error) from node 2";
  emu1->signal(SIGTERM);
  emu2->signal(SIGTERM);
  EXPECT_EQ(emu1->wait_for(10s), 0);
  EXPECT_NE(emu1->output().find("heartbeat consumer expired"), std::string::npos) << emu1->output();
}

}  // namespace
}  // namespace amr
