// HIL: the safety supervisor's transitions with the real control loop (`amr drive`) and two
// emulated wheel modules (`amr wheel-emu`) as separate processes on SocketCAN vcan0.
// Runs inside scripts/hil-vm (see CMakeLists.txt); fails, never skips, without vcan0.
//
// The checks are on order and states, from the drive's transition lines and candump's trace;
// times are bounded generously (a TCG VM on a shared host stalls for tens of milliseconds) and
// every measured figure is printed.
#include <gtest/gtest.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "amr/hal/socket_can_bus.hpp"
#include "amr/test_support/child_process.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace amr {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using Process = test_support::ChildProcess;

// 20 Hz: what a TCG VM sustains for four processes exchanging SocketCAN frames (see
// test/hil/can); the supervisor logic is rate-independent and unit-tested at 100 Hz.
constexpr int kRateHz = 20;
constexpr double kPeriodS = 1.0 / kRateHz;
constexpr double kCmdTimeoutS = 0.5;  // ControlConfig default
constexpr double kHeartbeatS = 0.1;   // CanConfig default producer time
// A TCG guest answers a SYNC late now and then (a 20 ms deadline was missed 3 cycles in a row
// at rest): 35 ms of the 50 ms period, and 6 misses (0.3 s, the heartbeat's 3 periods) before
// the supervisor stops for a missing TPDO.
constexpr int kTpdoMissLimit = 6;
// The modules' heartbeat consumer and RPDO deadline (0x1016, 0x1400:05). The default 300 ms
// was once outlasted by a stall of the whole guest on a loaded host: node 2 quick-stopped on
// "RPDO timeout", correctly, but outside the scenario. The module's own reaction to a silent
// master is test/hil/can's subject; here it only has to stay out of the way.
constexpr int kConsumerMs = 1000;

fs::path amr_binary() {
  return fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "bin" / "amr";
}

double wall_now() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

/// One `t=T wall=W ...` line of `amr drive`.
struct DriveLine {
  double t = 0.0;
  double wall = 0.0;
  std::string text;  // after the stamps
};

std::vector<DriveLine> drive_lines(const std::string& out) {
  std::vector<DriveLine> lines;
  std::istringstream in(out);
  for (std::string l; std::getline(in, l);) {
    DriveLine d;
    int used = 0;
    if (std::sscanf(l.c_str(), "t=%lf wall=%lf %n", &d.t, &d.wall, &used) == 2 && used > 0) {
      d.text = l.substr(static_cast<std::size_t>(used));
      lines.push_back(d);
    }
  }
  return lines;
}

/// A number after `key=` in `text` (e.g. "x=" in a transition line).
double field(const std::string& text, const std::string& key) {
  const auto at = text.find(" " + key + "=");
  return at == std::string::npos ? std::nan("") : std::stod(text.substr(at + key.size() + 2));
}

struct TraceFrame {
  double t;
  std::uint32_t id;
  std::string data;  // hex, upper case
};

// candump -L lines: "(1700000000.123456) vcan0 201#0F002C010000".
std::vector<TraceFrame> read_candump_log(const fs::path& file) {
  std::vector<TraceFrame> out;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string stamp, iface, frame;
    if (!(words >> stamp >> iface >> frame) || stamp.size() < 3 || stamp.front() != '(') {
      continue;
    }
    const auto hash = frame.find('#');
    if (hash == std::string::npos || hash == 0) {
      continue;
    }
    std::string data = frame.substr(hash + 1);
    std::transform(data.begin(), data.end(), data.begin(), ::toupper);
    out.push_back({std::stod(stamp.substr(1)),
                   static_cast<std::uint32_t>(std::stoul(frame.substr(0, hash), nullptr, 16)),
                   data});
  }
  return out;
}

std::uint32_t le(const std::string& hex, std::size_t byte, std::size_t bytes) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < bytes; ++i) {
    v |= static_cast<std::uint32_t>(std::stoul(hex.substr(2 * (byte + i), 2), nullptr, 16))
         << (8 * i);
  }
  return v;
}
std::uint16_t controlword(const TraceFrame& f) {
  return static_cast<std::uint16_t>(le(f.data, 0, 2));
}
std::int32_t rpdo_target(const TraceFrame& f) {
  return static_cast<std::int32_t>(le(f.data, 2, 4));
}
std::int32_t tpdo2_velocity(const TraceFrame& f) {
  return static_cast<std::int32_t>(le(f.data, 0, 4));
}

class HilControl : public ::testing::Test {
 protected:
  void SetUp() override {
    std::signal(SIGPIPE, SIG_IGN);
    auto bus = hal::SocketCanBus::open("vcan0");
    ASSERT_TRUE(bus.ok()) << "vcan0 is not usable here (" << bus.error().message
                          << "); run this test through scripts/hil-vm, as ctest does";
    ASSERT_TRUE(fs::exists(amr_binary())) << amr_binary();
  }

  bool wait_until(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
    const auto until = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < until) {
      if (pred()) {
        return true;
      }
      ::usleep(10000);
    }
    return pred();
  }

  std::unique_ptr<Process> start_emulator(int node) {
    auto p = std::make_unique<Process>(
        std::vector<std::string>{amr_binary(), "wheel-emu", "--iface", "vcan0", "--node",
                                 std::to_string(node), "--rt-priority", "60", "--stdin"},
        dir_.path() / ("emu" + std::to_string(node) + ".log"), true);
    EXPECT_TRUE(p->started());
    EXPECT_TRUE(wait_until([&] { return p->output().find("nmt=") != std::string::npos; }, 30s))
        << "emulator " << node << " did not start: " << p->output();
    return p;
  }

  /// The first drive line at index >= `from` containing every needle; waits up to `timeout`.
  std::optional<std::size_t> await(const std::vector<std::string>& needles, std::size_t from,
                                   std::chrono::milliseconds timeout = 20s) {
    std::optional<std::size_t> found;
    wait_until(
        [&] {
          lines_ = drive_lines(drive_->output());
          for (std::size_t i = from; i < lines_.size(); ++i) {
            if (std::all_of(needles.begin(), needles.end(), [&](const std::string& n) {
                  return lines_[i].text.find(n) != std::string::npos;
                })) {
              found = i;
              return true;
            }
          }
          return false;
        },
        timeout);
    return found;
  }
  /// Sends a command to the drive and returns the index of its echo ("input <cmd>").
  std::size_t command(const std::string& cmd) {
    EXPECT_TRUE(drive_->send(cmd)) << cmd;
    const auto at = await({"input " + cmd}, echo_from_);
    EXPECT_TRUE(at) << "no echo of \"" << cmd << "\":\n" << drive_->output();
    echo_from_ = at ? *at + 1 : echo_from_;
    return at.value_or(lines_.size());
  }
  const DriveLine& line(std::size_t i) const { return lines_.at(i); }
  /// No transition out of the fault state in lines [from, end).
  bool still_fault(std::size_t from) {
    lines_ = drive_lines(drive_->output());
    for (std::size_t i = from; i < lines_.size(); ++i) {
      if (lines_[i].text.find("state fault -> ") != std::string::npos &&
          lines_[i].text.find("state fault -> fault") == std::string::npos) {
        return false;
      }
    }
    return true;
  }
  /// Commands `v` and returns once the odometry reports it. The 1 m/s^2 ramp takes 0.3 s of
  /// loop time, but a TCG guest on a loaded host runs cycles late, so the speed is polled
  /// (up to 8 s) rather than assumed after a fixed sleep.
  void drive_up_to_speed(double v) {
    const std::size_t before = lines_.size();
    command("twist " + std::to_string(v).substr(0, 4) + " 0");
    ASSERT_TRUE(await({"-> driving"}, before)) << drive_->output();
    const auto until = std::chrono::steady_clock::now() + 8s;
    do {
      ::usleep(300000);
      const auto st = await({"status state=driving"}, command("status"));
      if (st && std::abs(field(line(*st).text, "v") - v) < 0.02) {
        return;
      }
    } while (std::chrono::steady_clock::now() < until);
  }

  test_support::TempDir dir_;
  std::unique_ptr<Process> drive_;
  std::vector<DriveLine> lines_;
  std::size_t echo_from_ = 0;
};

TEST_F(HilControl, SupervisorTransitionsOnVcan) {
  Process candump({"candump", "-L", "vcan0"}, dir_.path() / "trace.log");
  ASSERT_TRUE(candump.started());
  auto emu1 = start_emulator(1);
  auto emu2 = start_emulator(2);
  drive_ = std::make_unique<Process>(
      std::vector<std::string>{amr_binary(), "drive", "--iface", "vcan0", "--rate",
                               std::to_string(kRateHz), "--cmd-rate", "10", "--rt-priority", "70",
                               "--no-mlock", "--tpdo-deadline-ms", "35", "--tpdo-miss-limit",
                               std::to_string(kTpdoMissLimit), "--consumer-ms",
                               std::to_string(kConsumerMs)},
      dir_.path() / "drive.log", true);
  ASSERT_TRUE(drive_->started());
  const auto ready = await({"state booting -> ready"}, 0, 60s);
  ASSERT_TRUE(ready) << drive_->output() << emu1->output();

  // --- 1. normal drive -----------------------------------------------------------------
  drive_up_to_speed(0.3);
  const std::size_t status = command("status");
  const auto st = await({"status state=driving"}, status);
  ASSERT_TRUE(st) << drive_->output();
  std::printf("normal drive: %s\n", line(*st).text.c_str());
  EXPECT_NEAR(field(line(*st).text, "v"), 0.3, 0.03);

  // --- 2. command timeout -> controlled stop, not a fault -------------------------------
  const std::size_t silence = command("silence");
  const auto stale = await(
      {"state driving -> stopping", "reason=\"stale command\"", "mode=ramp_to_zero"}, silence);
  ASSERT_TRUE(stale) << drive_->output();
  const auto at_rest = await({"state stopping -> ready"}, *stale);
  ASSERT_TRUE(at_rest) << drive_->output();
  const double stale_after = line(*stale).t - line(silence).t;
  const double stop_s = line(*at_rest).t - line(*stale).t;
  const double v0 = field(line(*stale).text, "v");
  const double stop_m = field(line(*at_rest).text, "x") - field(line(*stale).text, "x");
  // The slower of our 1.5 m/s^2 and the module's 3000 rpm/s at the motor (1.26 m/s^2 at the
  // rim) governs; plus the command latency: up to two periods when a cycle runs late in the
  // guest (overruns happen there), and the motor lag. The speed is the larger of the
  // commanded 0.3 m/s and the odometry's, which a late cycle can under-read.
  const double v_stop = std::max(v0, 0.3);
  const double stop_budget_m = v_stop * v_stop / (2.0 * 1.25) + v_stop * (2 * kPeriodS + 0.05);
  std::printf(
      "command timeout: stopping %.3f s after the last input (cmd_timeout %.1f s), at rest "
      "after %.3f s more, %.3f m from %.3f m/s (budget %.3f m)\n",
      stale_after, kCmdTimeoutS, stop_s, stop_m, v0, stop_budget_m);
  EXPECT_GE(stale_after, kCmdTimeoutS - 0.1 - 0.02);  // the last command left <= 0.1 s before
  EXPECT_LE(stale_after, kCmdTimeoutS + 1.5);
  EXPECT_GT(v0, 0.25);
  EXPECT_LE(stop_m, stop_budget_m);
  EXPECT_FALSE(await({"-> fault"}, *at_rest, 300ms)) << "a stale command is not a fault";

  // --- 3. e-stop -> quick stop -> fault; recovery only on request, once released --------
  drive_up_to_speed(0.3);
  const std::size_t estop = command("estop on");
  const auto quick = await({"-> stopping", "reason=\"emergency stop\"", "mode=quick_stop"}, estop);
  ASSERT_TRUE(quick) << drive_->output();
  const auto estop_fault = await({"state stopping -> fault", "reason=\"emergency stop\""}, *quick);
  ASSERT_TRUE(estop_fault) << drive_->output();
  const double quick_s = line(*quick).t - line(estop).t;
  // The line carries its cycle's start: the input may land during that cycle's TPDO wait.
  std::printf(
      "e-stop: quick stop in the cycle starting %.3f s after the input (period %.3f s), "
      "at rest (fault) after %.3f s more\n",
      quick_s, kPeriodS, line(*estop_fault).t - line(*quick).t);
  EXPECT_GE(quick_s, -kPeriodS);
  EXPECT_LE(quick_s, 1.0);
  ::usleep(500000);  // twist is still streaming: fresh commands alone never leave fault
  EXPECT_TRUE(still_fault(*estop_fault)) << drive_->output();
  command("recover");  // refused while the e-stop is held
  ::usleep(500000);
  EXPECT_TRUE(still_fault(*estop_fault)) << drive_->output();
  command("estop off");  // released, but recovery stays explicit
  ::usleep(500000);
  EXPECT_TRUE(still_fault(*estop_fault)) << drive_->output();
  const std::size_t recover1 = command("recover");
  const auto out_of_estop = await({"state fault -> "}, recover1);
  ASSERT_TRUE(out_of_estop) << drive_->output();
  const auto driving_again = await({"-> driving"}, *out_of_estop);
  ASSERT_TRUE(driving_again) << drive_->output();
  std::printf("e-stop recovery: %s, driving %.3f s after the request\n",
              line(*out_of_estop).text.c_str(), line(*driving_again).t - line(recover1).t);
  const double estop_wall = line(estop).wall;
  const double estop_fault_wall = line(*estop_fault).wall;
  ::usleep(1200000);

  // --- 4. module fault (EMCY over-current on node 1) -> fault -> reset -> operation ------
  const std::size_t before_fault = lines_.size();
  const double fault_wall = wall_now();
  ASSERT_TRUE(emu1->send("fault over_current"));
  const auto module_stop =
      await({"-> stopping", "reason=\"module fault\"", "mode=zero_now"}, before_fault);
  ASSERT_TRUE(module_stop) << drive_->output();
  const auto module_line = await({"module node=1", "402=\"fault\""}, before_fault);
  ASSERT_TRUE(module_line) << drive_->output();
  const auto module_fault =
      await({"state stopping -> fault", "reason=\"module fault\""}, *module_stop);
  ASSERT_TRUE(module_fault) << drive_->output();
  std::printf("module fault: %s; supervisor stopping %.3f s after the injection\n",
              line(*module_line).text.c_str(), line(*module_stop).wall - fault_wall);
  EXPECT_LE(line(*module_stop).wall - fault_wall, 1.0);
  ::usleep(300000);
  EXPECT_TRUE(still_fault(*module_fault)) << drive_->output();
  const std::size_t recover2 = command("recover");
  const auto out_of_fault = await({"state fault -> "}, recover2);
  ASSERT_TRUE(out_of_fault) << drive_->output();
  const auto driving_after_reset = await({"-> driving"}, *out_of_fault);
  ASSERT_TRUE(driving_after_reset) << drive_->output();
  const double recover2_wall = line(recover2).wall;
  const double driving_after_reset_wall = line(*driving_after_reset).wall;
  std::printf("fault reset: driving again %.3f s after the request\n",
              line(*driving_after_reset).t - line(recover2).t);

  // --- 4b. a persistent fault (encoder) is never recovered while present ----------------
  ::usleep(1000000);
  const std::size_t before_encoder = lines_.size();
  ASSERT_TRUE(emu1->send("fault encoder"));
  const auto encoder_fault = await({"-> fault", "reason=\"module fault\""}, before_encoder);
  ASSERT_TRUE(encoder_fault) << drive_->output();
  command("recover");
  // DriveController keeps a request pending for 50 cycles (2.5 s here) while modules reset;
  // past that it lapses: clearing the condition later must not restart the robot.
  ::usleep(3000000);
  EXPECT_TRUE(still_fault(*encoder_fault)) << "recovered while the encoder fault persists:\n"
                                           << drive_->output();
  ASSERT_TRUE(emu1->send("clear"));
  ::usleep(500000);
  EXPECT_TRUE(still_fault(*encoder_fault)) << "recovered without a request:\n" << drive_->output();
  const std::size_t recover3 = command("recover");
  const auto out_of_encoder = await({"state fault -> "}, recover3);
  ASSERT_TRUE(out_of_encoder) << drive_->output();
  ASSERT_TRUE(await({"-> driving"}, *out_of_encoder)) << drive_->output();
  ::usleep(1200000);

  // --- 5. a module dies -> heartbeat loss detected by the master -> safe stop ------------
  const std::size_t before_kill = lines_.size();
  emu2->signal(SIGKILL);
  const double kill_wall = wall_now();
  ASSERT_EQ(emu2->wait_for(10s), 128 + SIGKILL);
  const auto first_stop = await({"-> stopping", "mode=zero_now"}, before_kill);
  ASSERT_TRUE(first_stop) << drive_->output();
  const auto lost = await({"module node=2", "lost=1", "fault=\"heartbeat lost\""}, before_kill);
  ASSERT_TRUE(lost) << drive_->output();
  const auto lost_reason = await({"reason=\"module lost\""}, before_kill);
  ASSERT_TRUE(lost_reason) << drive_->output();
  const double detect_s = line(*lost).wall - kill_wall;
  std::printf(
      "module killed: supervisor stops %.3f s later (%s); heartbeat loss detected after "
      "%.3f s (3 periods = %.1f s)\n",
      line(*first_stop).wall - kill_wall, line(*first_stop).text.c_str(), detect_s,
      3 * kHeartbeatS);
  // Lost after 3 heartbeat periods of silence; the last heartbeat left up to one period
  // before the kill, the check runs once per cycle.
  EXPECT_GE(detect_s, 2 * kHeartbeatS - 0.05);
  EXPECT_LE(detect_s, 3 * kHeartbeatS + kPeriodS + 1.0);
  EXPECT_LE(line(*first_stop).wall - kill_wall, detect_s + kPeriodS);
  ::usleep(1500000);  // node 1 ramps down
  const double lost_wall = line(*lost).wall;

  command("quit");
  EXPECT_EQ(drive_->wait_for(30s), 0) << drive_->output();
  std::string stats_line;
  {
    std::istringstream in(drive_->output());
    for (std::string l; std::getline(in, l);) {
      if (l.rfind("stats cycles=", 0) == 0) {
        stats_line = l;
      }
    }
  }
  ASSERT_FALSE(stats_line.empty()) << drive_->output();
  std::printf("loop: %s\n", stats_line.c_str());
  std::printf("--- supervisor transitions ---\n");
  for (const auto& l : drive_lines(drive_->output())) {
    if (l.text.find(" state ") != std::string::npos) {
      std::printf("%9.3f %s\n", l.t, l.text.c_str());
    }
  }
  const auto p50 = stats_line.find("period_us p50=");
  ASSERT_NE(p50, std::string::npos);
  EXPECT_NEAR(std::stod(stats_line.substr(p50 + 14)), kPeriodS * 1e6, 0.2 * kPeriodS * 1e6);
  emu1->signal(SIGTERM);
  EXPECT_EQ(emu1->wait_for(10s), 0);
  ::usleep(200000);
  candump.signal(SIGINT);
  (void)candump.wait_for(10s);

  // --- the CAN trace ----------------------------------------------------------------------
  const auto trace = read_candump_log(dir_.path() / "trace.log");
  ASSERT_GT(trace.size(), 500u);
  // How fast the emulated modules answer a SYNC here (what the TPDO deadline must allow).
  std::vector<double> answer_ms;
  int unanswered = 0;
  for (std::size_t i = 0; i < trace.size(); ++i) {
    if (trace[i].id != 0x080 || trace[i].t > lost_wall - 1.0) {
      continue;
    }
    bool got[2] = {false, false};
    double last = 0.0;
    for (std::size_t j = i + 1; j < trace.size() && trace[j].id != 0x080; ++j) {
      if (trace[j].id == 0x181 || trace[j].id == 0x182) {
        got[trace[j].id - 0x181] = true;
        last = trace[j].t;
      }
    }
    if (got[0] && got[1]) {
      answer_ms.push_back((last - trace[i].t) * 1e3);
    } else {
      ++unanswered;
    }
  }
  ASSERT_FALSE(answer_ms.empty());
  std::sort(answer_ms.begin(), answer_ms.end());
  std::printf(
      "trace: SYNC -> both TPDO1 p50 %.1f ms, p99 %.1f ms, max %.1f ms; %d of %zu "
      "SYNCs not answered by both before the next\n",
      answer_ms[answer_ms.size() / 2], answer_ms[answer_ms.size() * 99 / 100], answer_ms.back(),
      unanswered, answer_ms.size() + static_cast<std::size_t>(unanswered));
  auto first_after = [&](double wall, const std::function<bool(const TraceFrame&)>& pred) {
    for (const auto& f : trace) {
      if (f.t >= wall && pred(f)) {
        return std::optional<TraceFrame>(f);
      }
    }
    return std::optional<TraceFrame>();
  };
  // E-stop: quick stop (controlword 0x0002) to both modules, target 0.
  for (std::uint32_t id : {0x201u, 0x202u}) {
    const auto qs = first_after(estop_wall, [&](const TraceFrame& f) {
      return f.id == id && f.data.size() == 12 && controlword(f) == 0x0002;
    });
    ASSERT_TRUE(qs) << std::hex << id;
    std::printf("trace: quick stop to 0x%X %.3f s after the e-stop input\n", id,
                qs->t - estop_wall);
    EXPECT_EQ(rpdo_target(*qs), 0);
    EXPECT_LE(qs->t, estop_fault_wall);
  }
  // Module fault: the EMCY from node 1, then both wheels commanded to zero at once.
  const auto emcy = first_after(fault_wall, [](const TraceFrame& f) {
    return f.id == 0x081 && f.data.size() == 16 && f.data.rfind("1023", 0) == 0;
  });
  ASSERT_TRUE(emcy) << "EMCY 0x2310 (over-current) from node 1";
  int rpdos_until_zero = 0;
  for (const auto& f : trace) {
    if (f.t <= emcy->t || f.id != 0x202 || f.data.size() != 12) {
      continue;
    }
    ++rpdos_until_zero;
    if (rpdo_target(f) == 0) {
      break;
    }
  }
  std::printf("trace: EMCY %.3f s after the injection; node 2 commanded 0 in RPDO #%d after it\n",
              emcy->t - fault_wall, rpdos_until_zero);
  // The EMCY is handled in the cycle it arrives in; if it lands while that cycle's RPDO is
  // already on the wire, the next one carries the zero: within one cycle.
  EXPECT_GE(rpdos_until_zero, 1);
  EXPECT_LE(rpdos_until_zero, 2);
  for (const auto& f : trace) {
    if (f.id == 0x202 && f.data.size() == 12 && f.t > emcy->t + 2 * kPeriodS + 0.05 &&
        f.t < recover2_wall) {
      EXPECT_EQ(rpdo_target(f), 0) << "node 2 commanded while node 1 is in fault, at " << f.t;
    }
  }
  // Fault reset: a rising edge of controlword bit 7 to node 1, then 0x06 -> 0x07 -> 0x0F.
  std::vector<std::uint16_t> cws;
  for (const auto& f : trace) {
    if (f.id == 0x201 && f.data.size() == 12 && f.t >= recover2_wall &&
        f.t <= driving_after_reset_wall && (cws.empty() || cws.back() != controlword(f))) {
      cws.push_back(controlword(f));
    }
  }
  const std::vector<std::uint16_t> expected_tail{0x0006, 0x0007, 0x000F};
  ASSERT_GE(cws.size(), 4u);
  EXPECT_NE(std::find(cws.begin(), cws.end(), 0x0080), cws.end());
  EXPECT_TRUE(std::search(cws.begin(), cws.end(), expected_tail.begin(), expected_tail.end()) !=
              cws.end());
  // Module lost: never commanded again; node 1 held at zero and at rest.
  std::int32_t node1_velocity = 1;
  for (const auto& f : trace) {
    if (f.t <= lost_wall + 0.01) {
      continue;
    }
    EXPECT_NE(f.id, 0x202u) << "an RPDO to the lost node 2 at " << f.t;
    if (f.id == 0x201 && f.data.size() == 12) {
      EXPECT_EQ(rpdo_target(f), 0) << "node 1 commanded after node 2 was lost, at " << f.t;
    }
    if (f.id == 0x281 && f.data.size() == 8) {
      node1_velocity = tpdo2_velocity(f);
    }
  }
  EXPECT_EQ(node1_velocity, 0) << "node 1 did not come to rest after node 2 was lost";
}

TEST_F(HilControl, BadScriptIsRejectedWithFileLineAndExpectation) {
  const fs::path script = dir_.path() / "bad.script";
  std::ofstream(script) << "# a profile\ntwist 0.2 0\nwait 1\nestop maybe\n";
  Process drive({amr_binary(), "drive", "--iface", "vcan0", "--script", script.string()},
                dir_.path() / "bad.log");
  EXPECT_EQ(drive.wait_for(30s), 2);
  const std::string out = drive.output();
  EXPECT_NE(out.find(script.string() + ":4: \"estop maybe\": expected estop on or estop off"),
            std::string::npos)
      << out;
}

}  // namespace
}  // namespace amr
