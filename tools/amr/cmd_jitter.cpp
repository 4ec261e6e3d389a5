// amr jitter: period error of the real control-loop body, against cyclictest as the floor.
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "amr/control/drive_controller.hpp"
#include "amr/control/periodic_loop.hpp"
#include "amr/firmware_if/emulator/wheel_module_emulator.hpp"
#include "amr/firmware_if/wheel_module_driver.hpp"
#include "amr/hal/realtime.hpp"
#include "amr/hal/socket_can_bus.hpp"
#include "amr/hal/virtual_can_bus.hpp"
#include "args.hpp"
#include "command_registry.hpp"

namespace {

constexpr const char* kUsage =
    "usage: amr jitter [--rate HZ] [--seconds T] [--json] [--baseline] [--iface IF]\n"
    "                  [--priority P] [--cpu N]\n"
    "\n"
    "Runs the robot's real control-loop body (CiA 402 driver, odometry, limits, supervisor)\n"
    "at a fixed rate against two emulated wheel modules on an in-process VirtualCanBus (or on\n"
    "a SocketCAN interface with --iface, where `amr wheel-emu` answers), and reports the\n"
    "period error: actual cycle start minus its absolute deadline.\n"
    "  --rate HZ       loop rate, 1..1000 (default 1000)\n"
    "  --seconds T     duration (default 10)\n"
    "  --json          print one JSON object instead of a table\n"
    "  --baseline      also run cyclictest (rt-tests) with the same interval and duration\n"
    "                  and report ratio_p99 = our p99 / cyclictest p99\n"
    "  --priority P    SCHED_FIFO priority for both, where permitted (default 80)\n"
    "  --cpu N         pin the loop (and cyclictest) to CPU N\n";

struct CyclictestResult {
  double p99_us = 0.0;
  double max_us = 0.0;
};

// Runs cyclictest with a histogram and reads its JSON report.
CyclictestResult run_cyclictest(double rate_hz, double seconds, int priority, int cpu) {
  const auto report = std::filesystem::temp_directory_path() /
                      ("amr-cyclictest-" + std::to_string(getpid()) + ".json");
  std::vector<std::string> argv{"cyclictest", "-q",
                                "-i",         std::to_string(static_cast<long>(1e6 / rate_hz)),
                                "-D",         std::to_string(static_cast<long>(std::ceil(seconds))),
                                "-h",         "20000",
                                "-m",         "--json=" + report.string()};
  if (priority > 0) {
    argv.insert(argv.end(), {"-p", std::to_string(priority)});
  }
  if (cpu >= 0) {
    argv.insert(argv.end(), {"-a", std::to_string(cpu)});
  }
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> args;
    for (auto& a : argv) {
      args.push_back(a.data());
    }
    args.push_back(nullptr);
    if (freopen("/dev/null", "w", stdout) == nullptr) {
      _exit(126);
    }
    execvp("cyclictest", args.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error(WIFEXITED(status) && WEXITSTATUS(status) == 127
                                 ? "cyclictest not found (package rt-tests)"
                                 : "cyclictest failed");
  }
  std::ifstream in(report);
  const auto j = nlohmann::json::parse(in);
  std::filesystem::remove(report);
  const auto& thread = j.at("thread").at("0");
  CyclictestResult r;
  r.max_us = thread.at("max").get<double>();
  // Histogram: latency [us] -> count. p99 at the bin whose cumulative count reaches 99 %.
  std::vector<std::pair<long, double>> bins;
  double total = 0.0;
  for (const auto& [key, value] : thread.at("histogram").items()) {
    bins.emplace_back(std::stol(key), value.get<double>());
    total += value.get<double>();
  }
  std::sort(bins.begin(), bins.end());
  double seen = 0.0;
  r.p99_us = r.max_us;
  for (const auto& [us, count] : bins) {
    seen += count;
    if (seen >= 0.99 * total) {
      r.p99_us = static_cast<double>(us + 1);  // bin upper edge, as ours
      break;
    }
  }
  return r;
}

int run_jitter(std::span<const std::string> argv) {
  using namespace amr;
  const tools::Args args(argv, {"rate", "seconds", "iface", "priority", "cpu"},
                         {"json", "baseline"});
  const double rate = args.number_or("rate", 1000.0);
  const double seconds = args.number_or("seconds", 10.0);
  const int priority = static_cast<int>(args.integer_or("priority", 80));
  const int cpu = static_cast<int>(args.integer_or("cpu", -1));
  if (rate < 1.0 || rate > 1000.0) {
    throw tools::UsageError("--rate: expected a number in [1, 1000]");
  }
  if (seconds <= 0.0) {
    throw tools::UsageError("--seconds: expected a number > 0");
  }

  core::SteadyClock clock;
  config::WheelsConfig wheels;
  config::ControlConfig control;
  control.rate_hz = rate;
  firmware_if::DriverConfig driver_config;
  // The TPDOs must arrive well inside one period.
  driver_config.tpdo_deadline =
      std::min<core::Nanoseconds>(driver_config.tpdo_deadline, core::from_seconds(0.4 / rate));

  std::unique_ptr<hal::VirtualCanHub> hub;
  std::unique_ptr<hal::CanBus> master;
  std::vector<std::unique_ptr<hal::VirtualCanBus>> module_ports;
  std::vector<std::unique_ptr<firmware_if::emulator::WheelModuleEmulator>> emulators;
  std::vector<std::thread> emulator_threads;
  std::atomic<bool> stop_emulators{false};
  if (const auto iface = args.get("iface")) {
    auto bus = hal::SocketCanBus::open(*iface);
    if (!bus.ok()) {
      throw std::runtime_error(bus.error().message);
    }
    master = std::move(bus.value());
  } else {
    hub = std::make_unique<hal::VirtualCanHub>(clock, 1 << 14);
    master = hub->connect("master");
    for (std::uint8_t node : {std::uint8_t{1}, std::uint8_t{2}}) {
      module_ports.push_back(hub->connect("node" + std::to_string(node)));
      firmware_if::emulator::EmulatorConfig ec;
      ec.node_id = node;
      emulators.push_back(
          std::make_unique<firmware_if::emulator::WheelModuleEmulator>(*module_ports.back(), ec));
    }
    for (auto& e : emulators) {
      emulator_threads.emplace_back([&, emu = e.get()] {
        // The modules are separate hardware: just below the loop's priority they answer
        // promptly instead of queueing behind the machine's other work.
        hal::set_thread_name("wheel-emu");
        (void)hal::apply_realtime({priority > 1 ? priority - 1 : 0, -1, false});
        emu->run(clock, stop_emulators, std::chrono::microseconds(250));
      });
    }
  }
  firmware_if::WheelModuleDriver driver(*master, clock, driver_config);
  const auto booted = driver.boot();
  if (!booted.ok()) {
    stop_emulators = true;
    for (auto& t : emulator_threads) {
      t.join();
    }
    throw std::runtime_error("wheel modules did not boot: " + booted.error().message);
  }
  control::DriveController controller(driver, wheels, control);

  control::PeriodicLoop::Options options;
  options.name = "amr-jitter";
  options.rate_hz = rate;
  options.realtime = {priority, cpu, true};
  control::PeriodicLoop loop(options, [&](core::Nanoseconds now) {
    controller.command({{0.3, 0.2}, now});
    controller.cycle(now);
  });
  loop.start();
  if (!loop.realtime_refused().empty()) {
    std::cerr << "amr jitter: " << loop.realtime_refused() << "\n";
  }
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  loop.stop();
  stop_emulators = true;
  for (auto& t : emulator_threads) {
    t.join();
  }
  const auto stats = loop.stats();

  nlohmann::ordered_json j;
  j["rate_hz"] = rate;
  j["cycles"] = stats.cycles;
  j["overruns"] = stats.overruns;
  j["period_error_us"] = {{"p50", stats.wake_latency.p50_us},
                          {"p99", stats.wake_latency.p99_us},
                          {"p999", stats.wake_latency.p999_us},
                          {"max", stats.wake_latency.max_us}};
  j["execution_us"] = {{"p50", stats.execution.p50_us},
                       {"p99", stats.execution.p99_us},
                       {"max", stats.execution.max_us}};
  j["realtime"] = loop.realtime().fifo ? "SCHED_FIFO" : "SCHED_OTHER";
  j["bus"] = master->name();
  j["tpdo_missed"] = driver.stats().tpdo_missed;
  if (args.flag("baseline")) {
    const auto ct = run_cyclictest(rate, seconds, loop.realtime().fifo ? priority : 0, cpu);
    j["cyclictest"] = {{"p99_us", ct.p99_us}, {"max_us", ct.max_us}};
    j["ratio_p99"] = ct.p99_us > 0.0 ? stats.wake_latency.p99_us / ct.p99_us : 0.0;
  }
  if (args.flag("json")) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << j.dump(2) << "\n";
  }
  return 0;
}

}  // namespace

AMR_REGISTER_COMMAND(jitter, "period error of the control loop (vs cyclictest)", kUsage,
                     run_jitter);
