// Fault campaign (issue 17, label `faults`): 5 % CAN frame loss on the wheel bus. The robot's
// real control loop (`amr drive`: DriveController, CiA 402 driver, safety supervisor) and two
// emulated wheel modules (`amr wheel-emu`) on vcan0, in scripts/hil-vm with vcan's echo on
// (AMR_HIL_VCAN_ECHO=1) so that `tc netem` on vcan0 loses frames for every reader. What must
// hold: the misses are counted, the supervisor makes a controlled stop once its limit (3
// cycles in a row without a module's TPDOs) is passed, stays stopped without a request, and
// drives again on request once the bus is clean.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "amr/hal/socket_can_bus.hpp"
#include "amr/test_support/child_process.hpp"
#include "amr/test_support/run_command.hpp"
#include "amr/test_support/temp_dir.hpp"

namespace amr {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using Process = test_support::ChildProcess;

// The robot's defaults (robot.yaml: control.rate_hz 100 is more than needed here), 50 Hz as
// the HIL fleet runs; the TPDO miss limit is the default 3.
constexpr int kRateHz = 50;
constexpr int kTpdoMissLimit = 3;

fs::path amr_binary() {
  return fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "bin" / "amr";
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

struct DriveLine {
  double t = 0.0;
  std::string text;
};

std::vector<DriveLine> drive_lines(const std::string& out) {
  std::vector<DriveLine> lines;
  std::istringstream in(out);
  for (std::string l; std::getline(in, l);) {
    DriveLine d;
    double wall = 0.0;
    int used = 0;
    if (std::sscanf(l.c_str(), "t=%lf wall=%lf %n", &d.t, &wall, &used) == 2 && used > 0) {
      d.text = l.substr(static_cast<std::size_t>(used));
      lines.push_back(d);
    }
  }
  return lines;
}

/// The first line at index >= `from` containing every needle, waiting up to `timeout`.
std::optional<DriveLine> await(const Process& drive, const std::vector<std::string>& needles,
                               std::size_t& from, std::chrono::milliseconds timeout = 20s) {
  std::optional<DriveLine> found;
  wait_until(
      [&] {
        const auto lines = drive_lines(drive.output());
        for (std::size_t i = from; i < lines.size(); ++i) {
          bool all = true;
          for (const auto& n : needles) {
            all = all && lines[i].text.find(n) != std::string::npos;
          }
          if (all) {
            found = lines[i];
            from = i + 1;
            return true;
          }
        }
        return false;
      },
      timeout);
  return found;
}

struct Shell {
  int status = -1;  ///< exit status, -1 if it did not run or was killed
  std::string output;
};
Shell sh(const std::string& command) {
  int raw = -1;
  Shell r;
  r.output = test_support::run_command(command + " 2>&1", raw);
  r.status = raw != -1 && WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

/// iproute2's tc by path: busybox's sh (popen's /bin/sh in the VM) runs its own tc applet,
/// which has no netem, in preference to PATH.
std::string tc() {
  for (const char* p : {"/usr/sbin/tc", "/sbin/tc", "/usr/bin/tc"}) {
    std::error_code ec;
    const auto target = fs::canonical(p, ec);
    if (!ec && target.filename() != "busybox") {
      return target.string();
    }
  }
  return "tc";
}

std::size_t line_count(const Process& drive) {
  return drive_lines(drive.output()).size();
}

/// "Sent N pkt ... dropped D" of the netem qdisc on vcan0.
std::pair<long, long> netem_counts() {
  const auto r = sh(tc() + " -s qdisc show dev vcan0");
  long bytes = -1, sent = -1, dropped = -1;
  const auto s = r.output.find("Sent ");
  if (s != std::string::npos) {
    std::sscanf(r.output.c_str() + s, "Sent %ld bytes %ld pkt (dropped %ld", &bytes, &sent,
                &dropped);
  }
  return {sent, dropped};
}

TEST(HilCanFrameLoss, FivePercentLossIsCountedStopsTheRobotAndRecoversOnRequest) {
  std::signal(SIGPIPE, SIG_IGN);
  ASSERT_TRUE(hal::SocketCanBus::open("vcan0").ok())
      << "vcan0 is not usable here; run this test through scripts/hil-vm, as ctest does";
  test_support::TempDir dir;
  std::vector<std::unique_ptr<Process>> emus;
  for (int node : {1, 2}) {
    emus.push_back(std::make_unique<Process>(
        std::vector<std::string>{amr_binary(), "wheel-emu", "--iface", "vcan0", "--node",
                                 std::to_string(node), "--rt-priority", "60", "--stdin"},
        dir.path() / ("emu" + std::to_string(node) + ".log"), true));
    ASSERT_TRUE(
        wait_until([&] { return emus.back()->output().find("nmt=") != std::string::npos; }, 30s))
        << emus.back()->output();
  }
  Process drive({amr_binary(), "drive", "--iface", "vcan0", "--rate", std::to_string(kRateHz),
                 "--cmd-rate", "10", "--rt-priority", "70", "--no-mlock", "--tpdo-miss-limit",
                 std::to_string(kTpdoMissLimit)},
                dir.path() / "drive.log", true);
  std::size_t at = 0;
  ASSERT_TRUE(await(drive, {"state booting -> ready"}, at, 60s)) << drive.output();
  ASSERT_TRUE(drive.send("twist 0.3 0"));
  ASSERT_TRUE(await(drive, {"-> driving"}, at)) << drive.output();
  ::usleep(1000000);  // up to speed, on a clean bus: no stop
  ASSERT_FALSE(await(drive, {"-> stopping"}, at, 0ms)) << drive.output();

  // --- 5 % of all frames on vcan0 lost (SYNC, PDOs, heartbeats, both directions) ---------
  const auto added = sh(tc() + " qdisc add dev vcan0 root netem loss 5%");
  ASSERT_EQ(added.status, 0) << added.output;
  const auto t_loss = std::chrono::steady_clock::now();
  const std::size_t loss_from = line_count(drive);
  at = loss_from;
  const auto stop = await(drive, {"-> stopping", "reason=\"TPDO missing\""}, at, 60s);
  ASSERT_TRUE(stop) << "no stop for missing TPDOs within 60 s of 5 % loss:\n" << drive.output();
  const double to_stop_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_loss).count();
  const auto fault = await(drive, {"stopping -> fault"}, at, 20s);
  ASSERT_TRUE(fault) << drive.output();
  const auto [sent, dropped] = netem_counts();
  EXPECT_GT(dropped, 0) << "netem dropped nothing: is vcan's echo on (AMR_HIL_VCAN_ECHO=1)?";

  // --- clean bus, but no recovery without a request; then one request --------------------
  const auto removed = sh(tc() + " qdisc del dev vcan0 root");
  ASSERT_EQ(removed.status, 0) << removed.output;
  ::usleep(1500000);
  std::size_t probe = at;
  EXPECT_FALSE(await(drive, {"state fault -> "}, probe, 0ms)) << "left fault without a request:\n"
                                                              << drive.output();
  const auto t_recover = std::chrono::steady_clock::now();
  ASSERT_TRUE(drive.send("recover"));
  const auto out_of_fault = await(drive, {"state fault -> "}, at, 20s);
  ASSERT_TRUE(out_of_fault) << drive.output();
  ASSERT_TRUE(await(drive, {"-> driving"}, at, 20s)) << drive.output();
  const double to_drive_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_recover).count();
  ::usleep(1000000);
  std::size_t after = at;
  EXPECT_FALSE(await(drive, {"-> stopping"}, after, 0ms)) << "stopped again on a clean bus";

  ASSERT_TRUE(drive.send("twist 0 0"));
  ASSERT_TRUE(drive.send("quit"));
  EXPECT_EQ(drive.wait_for(30s), 0) << drive.output();
  const std::string out = drive.output();
  const auto m = out.find("tpdo_missed=");
  ASSERT_NE(m, std::string::npos) << out;
  const long missed = std::strtol(out.c_str() + m + 12, nullptr, 10);
  EXPECT_GT(missed, 0) << "the driver counted no missed TPDO";
  std::printf(
      "fault CAN loss 5%%: stop (TPDO missing, %d cycles) %.2f s after the loss began: %s; "
      "fault: %s; netem on vcan0: %ld frames passed, %ld dropped (%.1f %%); the driver counted "
      "%ld missed TPDOs; bus clean: still in fault after 1.5 s; recover -> driving in %.2f s "
      "(%s)\n",
      kTpdoMissLimit, to_stop_s, stop->text.c_str(), fault->text.c_str(), sent, dropped,
      sent + dropped > 0
          ? 100.0 * static_cast<double>(dropped) / static_cast<double>(sent + dropped)
          : 0.0,
      missed, to_drive_s, out_of_fault->text.c_str());
  for (auto& e : emus) {
    e->signal(SIGTERM);
    (void)e->wait_for(10s);
  }
}

}  // namespace
}  // namespace amr
