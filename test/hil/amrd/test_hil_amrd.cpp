// amrd on SocketCAN vcan0 against two `amr wheel-emu` processes, with a real traffic server
// over Fast DDS: it boots the modules, drives a goal from `amr ctl goto`, and on SIGTERM leaves
// the modules at target 0 with the drives switched off (controlword 0x0006 on the wire).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <thread>

#include "amr/hal/socket_can_bus.hpp"
#include "amr/test_support/child_process.hpp"
#include "amr/test_support/run_command.hpp"
#include "amr/test_support/temp_dir.hpp"
#include "amr/traffic/control_channel.hpp"

namespace amr {
namespace {

namespace fs = std::filesystem;
using Process = test_support::ChildProcess;
using namespace std::chrono_literals;

fs::path bin(const std::string& name) {
  return fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "bin" / name;
}

bool wait_until(const std::function<bool()>& pred, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    if (pred()) {
      return true;
    }
    std::this_thread::sleep_for(20ms);
  }
  return pred();
}

bool contains(const Process& p, const std::string& needle) {
  return p.output().find(needle) != std::string::npos;
}

/// The module's "402=ready to switch on v=V" line came, with |V| < 1 velocity unit.
bool switched_off_standing(const Process& module) {
  const std::string out = module.output();
  const std::string key = "402=ready to switch on v=";
  for (auto at = out.find(key); at != std::string::npos; at = out.find(key, at + 1)) {
    if (std::abs(std::strtod(out.c_str() + at + key.size(), nullptr)) < 1.0) {
      return true;
    }
  }
  return false;
}

TEST(HilAmrd, BootsDrivesAndStopsCleanlyOnVcan) {
  std::signal(SIGPIPE, SIG_IGN);
  auto bus = hal::SocketCanBus::open("vcan0");
  ASSERT_TRUE(bus.ok()) << "vcan0 is not usable here (" << bus.error().message
                        << "); run this test through scripts/hil-vm, as ctest does";
  test_support::TempDir dir;
  std::string pgm = "P5\n120 60\n255\n";
  for (int y = 0; y < 60; ++y) {
    for (int x = 0; x < 120; ++x) {
      pgm.push_back(static_cast<char>(x == 0 || y == 0 || x == 119 || y == 59 ? 0 : 254));
    }
  }
  dir.write("room.pgm", pgm);
  dir.write("room.yaml",
            "image: room.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\nnegate: 0\n"
            "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: trinary\n");
  const std::string socket = (dir.path() / "ctl.sock").string();
  dir.write("traffic.yaml", "comm: {domain_id: 141}\nmap: room.yaml\ncontrol_socket: ctl.sock\n");
  // A TCG VM with sanitizers: 50 Hz and a lenient TPDO miss limit; no mlockall under ASan.
  dir.write("robot.yaml",
            "can: {interface: vcan0}\n"
            "control: {lock_memory: false, rate_hz: 50, tpdo_miss_limit: 25}\n"
            "costmap: {layers: [static, inflation]}\n"
            "amcl: {min_particles: 100, max_particles: 300}\n");

  Process candump({"candump", "-L", "vcan0"}, dir.path() / "trace.log");
  ASSERT_TRUE(candump.started());
  std::vector<std::unique_ptr<Process>> modules;
  for (int node : {1, 2}) {
    modules.push_back(std::make_unique<Process>(
        std::vector<std::string>{bin("amr").string(), "wheel-emu", "--iface", "vcan0", "--node",
                                 std::to_string(node)},
        dir.path() / ("emu" + std::to_string(node) + ".log")));
    ASSERT_TRUE(wait_until([&] { return contains(*modules.back(), "nmt="); }, 60s))
        << modules.back()->output();
  }
  Process server(
      {bin("amr-traffic-server").string(), "--config", (dir.path() / "traffic.yaml").string()},
      dir.path() / "server.log");
  ASSERT_TRUE(
      wait_until([&] { return traffic::control_request(socket, "status", 200ms).ok(); }, 60s))
      << server.output();
  Process amrd(
      {bin("amrd").string(), "--config", (dir.path() / "robot.yaml").string(), "--robot", "amr_a",
       "--lidar", "none", "--pose", "1,1.5,0", "--domain", "141", "--rt-priority", "0"},
      dir.path() / "amrd.log");
  ASSERT_TRUE(wait_until([&] { return contains(amrd, "amrd: ready"); }, 120s)) << amrd.output();
  EXPECT_TRUE(contains(amrd, "CAN vcan0")) << amrd.output();

  int st = -1;
  const std::string reply = test_support::run_command(
      bin("amr").string() + " ctl --domain 141 --timeout-s 30 goto amr_a 4.5 1.5 0 2>&1", st);
  ASSERT_EQ(WEXITSTATUS(st), 0) << reply << amrd.output();
  ASSERT_TRUE(wait_until([&] { return contains(amrd, "amrd: state driving"); }, 30s))
      << amrd.output();
  std::this_thread::sleep_for(1500ms);  // moving: the modules turn
  EXPECT_TRUE(wait_until([&] { return contains(*modules[0], "402=operation enabled v="); }, 5s))
      << modules[0]->output();

  amrd.signal(SIGTERM);
  EXPECT_EQ(amrd.wait_for(60s), 0) << amrd.output();
  EXPECT_TRUE(contains(amrd, "shutdown: wheels stopped, drives disabled")) << amrd.output();
  EXPECT_TRUE(contains(amrd, "exit 0 after SIGTERM")) << amrd.output();
  for (auto& m : modules) {
    // The module itself went to "ready to switch on" (power stage off) standing still.
    EXPECT_TRUE(wait_until([&] { return switched_off_standing(*m); }, 10s)) << m->output();
  }
  candump.signal(SIGINT);
  (void)candump.wait_for(10s);
  // The last RPDO to each module: controlword 0x0006 (shutdown), target velocity 0.
  const std::string trace = candump.output();
  for (const char* id : {" vcan0 201#", " vcan0 202#"}) {
    const auto at = trace.rfind(id);
    ASSERT_NE(at, std::string::npos) << id;
    EXPECT_EQ(trace.substr(at + 11, 12), "060000000000") << trace.substr(at, 40);
  }
  for (auto& m : modules) {
    m->signal(SIGINT);
    (void)m->wait_for(10s);
  }
  server.signal(SIGINT);
  EXPECT_EQ(server.wait_for(20s), 0) << server.output();
}

}  // namespace
}  // namespace amr
