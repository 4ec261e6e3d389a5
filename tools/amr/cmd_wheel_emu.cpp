// `amr wheel-emu`: the wheel-module firmware emulator on a SocketCAN interface.
#include <pthread.h>
#include <sched.h>

#include <csignal>
#include <cstdio>
#include <iostream>
#include <thread>

#include "amr/firmware_if/emulator/wheel_module_emulator.hpp"
#include "amr/hal/socket_can_bus.hpp"
#include "args.hpp"
#include "command_registry.hpp"

namespace {

constexpr const char* kUsage =
    "usage: amr wheel-emu --iface IF --node N [--seconds S] [--counts-per-rev C]\n"
    "                     [--time-constant-s T] [--fault-after S --fault over_current|encoder]\n"
    "Runs one emulated CiA 402 wheel module (node N) on SocketCAN interface IF until\n"
    "SIGINT/SIGTERM or S seconds. Prints NMT and CiA 402 state changes, one line each:\n"
    "  <t_s> node <N>: nmt=<state> 402=<state> v=<velocity> [heartbeat consumer expired]\n";

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop.store(true);
}

int run_wheel_emu(std::span<const std::string> argv) {
  using namespace amr;
  tools::Args args(argv,
                   {"iface", "node", "seconds", "counts-per-rev", "time-constant-s", "fault-after",
                    "fault", "period-ms", "rt-priority"},
                   {});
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
  while (!g_stop.load()) {
    clock.sleep_until(clock.now() + std::chrono::milliseconds(2));
    const double t = core::to_seconds(clock.now() - t0);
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
