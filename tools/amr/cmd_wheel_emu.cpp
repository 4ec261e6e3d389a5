// `amr wheel-emu`: the wheel-module firmware emulator on a SocketCAN interface.
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "amr/firmware_if/emulator/wheel_module_emulator.hpp"
#include "amr/hal/socket_can_bus.hpp"
#include "args.hpp"
#include "command_registry.hpp"

namespace {

constexpr const char* kUsage =
    "usage: amr wheel-emu --iface IF --node N [--seconds S] [--counts-per-rev C]\n"
    "                     [--time-constant-s T] [--fault-after S --fault over_current|encoder]\n"
    "                     [--stdin]\n"
    "Runs one emulated CiA 402 wheel module (node N) on SocketCAN interface IF until\n"
    "SIGINT/SIGTERM or S seconds. Prints NMT and CiA 402 state changes, one line each:\n"
    "  <t_s> node <N>: nmt=<state> 402=<state> v=<velocity> [heartbeat consumer expired]\n"
    "--stdin reads commands, one per line, while it runs (a test harness injecting faults):\n"
    "  fault over_current   transient fault (EMCY 0x2310); a fault reset clears it\n"
    "  fault encoder        persistent fault (EMCY 0x7305) until `clear`\n"
    "  clear                the persistent fault condition disappears\n"
    "  quit                 stop (as SIGTERM); end of input only stops reading\n"
    "Each accepted command is echoed as \"<t_s> node <N>: command <line>\"; a bad one is\n"
    "reported on stderr and ignored.\n";

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop.store(true);
}

/// Complete lines read so far from a non-blocking descriptor; false once it reached EOF.
bool read_lines(int fd, std::string& pending, std::vector<std::string>& lines) {
  char buf[256];
  const ssize_t n = ::read(fd, buf, sizeof buf);
  if (n == 0) {
    return false;
  }
  if (n > 0) {
    pending.append(buf, static_cast<std::size_t>(n));
  }
  for (auto nl = pending.find('\n'); nl != std::string::npos; nl = pending.find('\n')) {
    std::string line = pending.substr(0, nl);
    pending.erase(0, nl + 1);
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) {
      line.pop_back();
    }
    if (!line.empty()) {
      lines.push_back(std::move(line));
    }
  }
  return true;
}

int run_wheel_emu(std::span<const std::string> argv) {
  using namespace amr;
  tools::Args args(argv,
                   {"iface", "node", "seconds", "counts-per-rev", "time-constant-s", "fault-after",
                    "fault", "period-ms", "rt-priority"},
                   {"stdin"});
  const std::string iface = args.required("iface");
  const long long node = args.integer_or("node", 1);
  if (node < 1 || node > 127)
    throw tools::UsageError("--node: expected 1..127");
  const double seconds = args.number_or("seconds", 0.0);
  const double fault_after = args.number_or("fault-after", -1.0);
  const std::string fault = args.get_or("fault", "over_current");
  if (fault != "over_current" && fault != "encoder") {
    throw tools::UsageError("--fault: expected over_current or encoder, got \"" + fault + "\"");
  }
  auto bus = hal::SocketCanBus::open(iface);
  if (!bus.ok()) {
    std::cerr << "amr wheel-emu: " << bus.error().message << "\n";
    return 1;
  }
  firmware_if::emulator::EmulatorConfig cfg;
  cfg.node_id = static_cast<std::uint8_t>(node);
  cfg.encoder_counts_per_rev = static_cast<int>(args.integer_or("counts-per-rev", 4096));
  cfg.counts_per_s_per_velocity_unit = cfg.encoder_counts_per_rev / 60.0;
  cfg.motor_time_constant_s = args.number_or("time-constant-s", 0.01);
  firmware_if::emulator::WheelModuleEmulator emu(**bus, cfg);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  core::SteadyClock clock;
  const auto t0 = clock.now();
  const auto period = std::chrono::milliseconds(args.integer_or("period-ms", 5));
  const int rt_priority = static_cast<int>(args.integer_or("rt-priority", 0));
  std::thread firmware([&] {
    if (rt_priority > 0) {
      sched_param sp{};
      sp.sched_priority = rt_priority;
      if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) != 0) {
        std::fprintf(stderr, "amr wheel-emu: SCHED_FIFO %d not permitted; running unprivileged\n",
                     rt_priority);
      }
    }
    emu.run(clock, g_stop, period);
  });
  firmware_if::emulator::EmulatorSnapshot last{};
  bool first = true, faulted = false;
  bool reading = args.flag("stdin");
  std::string pending;
  std::vector<std::string> lines;
  while (!g_stop.load()) {
    if (reading) {
      pollfd pfd{STDIN_FILENO, POLLIN, 0};
      if (::poll(&pfd, 1, 2) > 0) {
        reading = read_lines(STDIN_FILENO, pending, lines);
      }
    } else {
      clock.sleep_until(clock.now() + std::chrono::milliseconds(2));
    }
    const double t = core::to_seconds(clock.now() - t0);
    for (const std::string& line : lines) {
      using firmware_if::emulator::InjectedFault;
      if (line == "fault over_current" || line == "fault encoder") {
        emu.inject_fault(line == "fault encoder" ? InjectedFault::encoder_error
                                                 : InjectedFault::over_current);
      } else if (line == "clear") {
        emu.clear_fault_condition();
      } else if (line == "quit") {
        g_stop.store(true);
      } else {
        std::fprintf(stderr,
                     "amr wheel-emu: stdin: unknown command \"%s\" (expected fault "
                     "over_current, fault encoder, clear or quit)\n",
                     line.c_str());
        continue;
      }
      std::printf("%.3f node %lld: command %s\n", t, node, line.c_str());
      std::fflush(stdout);
    }
    lines.clear();
    if (seconds > 0 && t >= seconds)
      g_stop.store(true);
    if (!faulted && fault_after >= 0 && t >= fault_after) {
      emu.inject_fault(fault == "encoder" ? firmware_if::emulator::InjectedFault::encoder_error
                                          : firmware_if::emulator::InjectedFault::over_current);
      faulted = true;
    }
    const auto s = emu.snapshot();
    const bool moving = s.velocity != 0.0;
    if (first || s.nmt != last.nmt || s.state != last.state ||
        s.heartbeat_consumer_expired != last.heartbeat_consumer_expired ||
        (moving != (last.velocity != 0.0))) {
      const auto nmt = firmware_if::canopen::to_string(s.nmt);
      const auto st = firmware_if::cia402::to_string(s.state);
      std::printf("%.3f node %lld: nmt=%.*s 402=%.*s v=%.1f%s\n", t, node,
                  static_cast<int>(nmt.size()), nmt.data(), static_cast<int>(st.size()), st.data(),
                  s.velocity, s.heartbeat_consumer_expired ? " heartbeat consumer expired" : "");
      std::fflush(stdout);
      last = s;
      first = false;
    }
  }
  firmware.join();
  return 0;
}

}  // namespace

// Registered by hand: the command name has a hyphen, which the macro's identifier cannot.
static const amr::tools::Registrar kWheelEmuRegistrar{amr::tools::Command{
    "wheel-emu", "emulated CiA 402 wheel module on SocketCAN", kUsage, run_wheel_emu}};
