// `amr can`: scan, enable, drive and dump the wheel modules on a SocketCAN interface.
#include <sched.h>

#include <csignal>
#include <cstdio>
#include <iostream>
#include <vector>

#include "amr/firmware_if/canopen.hpp"
#include "amr/firmware_if/describe.hpp"
#include "amr/firmware_if/wheel_module_driver.hpp"
#include "amr/hal/socket_can_bus.hpp"
#include "args.hpp"
#include "command_registry.hpp"

namespace {

using namespace amr;

constexpr const char* kUsage =
    "usage: amr can --iface IF scan [--nodes 1,2]\n"
    "       amr can --iface IF enable [--nodes 1,2]\n"
    "       amr can --iface IF drive [--nodes 1,2] --rpm N [--seconds S] [--rate HZ]\n"
    "       amr can --iface IF dump [--seconds S] [--count N]\n"
    "common: [--heartbeat-ms 100] [--consumer-ms 300] [--sdo-timeout-s 0.1] [--rt-priority P]\n"
    "  scan    SDO-reads device type 0x1000 and vendor 0x1018:01 of each node (default 1..127)\n"
    "  enable  boots the nodes (NMT reset comm, SDO set-up, NMT start) to operation enabled\n"
    "  drive   enable, then drive every node at N rpm for S seconds (SYNC at --rate Hz),\n"
    "          printing state, speed and position; exits 1 if a module faults or is lost\n"
    "          (enabling waits up to 5 s)\n"
    "  dump    prints every frame decoded in words (CiA 301/402), like candump\n";

std::atomic<bool> g_stop{false};
void on_signal(int) {
  g_stop.store(true);
}

std::vector<std::uint8_t> parse_nodes(const tools::Args& args, std::vector<std::string> fallback) {
  std::vector<std::uint8_t> nodes;
  for (const std::string& s : args.list_or("nodes", std::move(fallback))) {
    char* end = nullptr;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (end == s.c_str() || *end != '\0' || v < 1 || v > 127) {
      throw tools::UsageError("--nodes: expected node ids 1..127, got \"" + s + "\"");
    }
    nodes.push_back(static_cast<std::uint8_t>(v));
  }
  return nodes;
}

int scan(hal::CanBus& bus, const std::vector<std::uint8_t>& nodes) {
  core::SteadyClock clock;
  hal::CanFrame f;
  while (bus.receive(f, core::Nanoseconds{0}) == hal::ReceiveStatus::frame) {
  }
  for (std::uint8_t n : nodes) {
    (void)bus.send(firmware_if::canopen::encode_sdo_upload_request(n, 0x1000, 0));
    (void)bus.send(firmware_if::canopen::encode_sdo_upload_request(n, 0x1018, 1));
  }
  std::vector<std::uint32_t> type(128, 0), vendor(128, 0);
  std::vector<bool> seen(128, false);
  const auto until = clock.now() + std::chrono::milliseconds(300);
  while (clock.now() < until) {
    if (bus.receive(f, until - clock.now()) != hal::ReceiveStatus::frame)
      continue;
    const auto r = firmware_if::canopen::decode_sdo_response(f);
    if (!r.ok() || r.value.kind != firmware_if::canopen::SdoKind::upload)
      continue;
    seen[r.value.node] = true;
    (r.value.index == 0x1000 ? type : vendor)[r.value.node] = r.value.value;
  }
  int found = 0;
  for (std::uint8_t n : nodes) {
    if (!seen[n])
      continue;
    ++found;
    std::printf("node %u: device type 0x%08X%s, vendor id 0x%08X\n", n, type[n],
                (type[n] & 0xFFFF) == 402 ? " (CiA 402 drive)" : "", vendor[n]);
  }
  std::printf("%d node(s) answered on %.*s\n", found, static_cast<int>(bus.name().size()),
              bus.name().data());
  return found > 0 ? 0 : 1;
}

void print_status(const firmware_if::WheelModuleDriver& d, double t) {
  std::printf("t=%.2f s", t);
  for (std::size_t i = 0; i < d.module_count(); ++i) {
    const auto& m = d.module(i);
    const auto st = firmware_if::cia402::to_string(m.state);
    std::printf(
        " | node %u: %.*s v=%d (cmd %d) pos=%d%s%.*s", m.node, static_cast<int>(st.size()),
        st.data(), m.velocity, m.commanded_velocity, m.position_counts, m.lost ? " LOST" : "",
        static_cast<int>(m.fault == firmware_if::ModuleFault::none ? 0 : m.last_fault_name.size()),
        m.last_fault_name.data());
  }
  std::printf("\n");
  std::fflush(stdout);
}

int drive(hal::CanBus& bus, const tools::Args& args, const std::vector<std::uint8_t>& nodes,
          bool move) {
  core::SteadyClock clock;
  firmware_if::DriverConfig cfg;
  cfg.node_count = std::min(nodes.size(), firmware_if::kMaxWheelModules);
  for (std::size_t i = 0; i < cfg.node_count; ++i)
    cfg.nodes[i] = nodes[i];
  cfg.heartbeat_producer_ms = static_cast<std::uint16_t>(args.integer_or("heartbeat-ms", 100));
  cfg.heartbeat_consumer_ms = static_cast<std::uint16_t>(args.integer_or("consumer-ms", 300));
  cfg.sdo_timeout = core::from_seconds(args.number_or("sdo-timeout-s", 0.1));
  cfg.tpdo_deadline = std::chrono::milliseconds(5);
  const double rate = args.number_or("rate", 100.0);
  if (!(rate >= 1.0 && rate <= 1000.0))
    throw tools::UsageError("--rate: expected 1..1000 Hz");
  const double seconds = args.number_or("seconds", move ? 5.0 : 0.0);
  const auto rpm = static_cast<std::int32_t>(args.integer_or("rpm", 0));
  firmware_if::WheelModuleDriver driver(bus, clock, cfg);
  const auto t0 = clock.now();
  if (auto st = driver.boot(); !st.ok()) {
    std::cerr << "amr can: boot failed: " << st.error().message << "\n";
    return 1;
  }
  std::printf("booted %zu node(s) in %.3f s\n", cfg.node_count, core::to_seconds(clock.now() - t0));
  const auto period = core::from_seconds(1.0 / rate);
  auto next = clock.now();
  const auto enable_until = clock.now() + std::chrono::seconds(5);
  while (!driver.all_enabled() && clock.now() < enable_until && !g_stop.load()) {
    (void)driver.cycle();
    next += period;
    clock.sleep_until(next);
  }
  if (!driver.all_enabled()) {
    print_status(driver, core::to_seconds(clock.now() - t0));
    std::cerr << "amr can: modules did not reach operation enabled within 5 s\n";
    return 1;
  }
  std::printf("operation enabled after %.3f s\n", core::to_seconds(clock.now() - t0));
  const auto start = clock.now();
  auto next_print = start;
  int rc = 0;
  while (!g_stop.load() && clock.now() - start < core::from_seconds(seconds)) {
    for (std::size_t i = 0; i < driver.module_count(); ++i)
      driver.set_velocity(i, move ? rpm : 0);
    const auto status = driver.cycle();
    if (status == firmware_if::CycleStatus::stopped) {
      rc = 1;
    }
    if (clock.now() >= next_print) {
      print_status(driver, core::to_seconds(clock.now() - t0));
      next_print += std::chrono::milliseconds(500);
    }
    next += period;
    if (next < clock.now())
      next = clock.now();
    clock.sleep_until(next);
  }
  print_status(driver, core::to_seconds(clock.now() - t0));
  const auto s = driver.stats();
  std::printf(
      "cycles %llu, TPDO missed %llu, malformed %llu, bus tx %llu rx %llu dropped %llu "
      "enobufs %llu\n",
      static_cast<unsigned long long>(s.cycles), static_cast<unsigned long long>(s.tpdo_missed),
      static_cast<unsigned long long>(s.malformed_frames),
      static_cast<unsigned long long>(s.bus.tx_frames),
      static_cast<unsigned long long>(s.bus.rx_frames),
      static_cast<unsigned long long>(s.bus.rx_dropped),
      static_cast<unsigned long long>(s.bus.enobufs));
  return rc;
}

int dump(hal::CanBus& bus, const tools::Args& args) {
  core::SteadyClock clock;
  const double seconds = args.number_or("seconds", 0.0);
  const long long count = args.integer_or("count", 0);
  const auto t0 = clock.now();
  long long n = 0;
  hal::CanFrame f;
  std::printf("listening on %.*s\n", static_cast<int>(bus.name().size()), bus.name().data());
  std::fflush(stdout);
  while (!g_stop.load() && (count == 0 || n < count) &&
         (seconds <= 0 || clock.now() - t0 < core::from_seconds(seconds))) {
    if (bus.receive(f, std::chrono::milliseconds(50)) != hal::ReceiveStatus::frame)
      continue;
    ++n;
    const std::string raw = firmware_if::to_candump(f);
    std::printf("%10.6f %-22s %s\n", core::to_seconds(f.timestamp - t0), raw.c_str(),
                firmware_if::describe(f).c_str());
    std::fflush(stdout);
  }
  return 0;
}

int run_can(std::span<const std::string> argv) {
  tools::Args args(argv,
                   {"iface", "nodes", "rpm", "seconds", "rate", "count", "heartbeat-ms",
                    "consumer-ms", "sdo-timeout-s", "rt-priority"},
                   {});
  if (args.positional().size() != 1) {
    throw tools::UsageError("expected one of scan, enable, drive, dump");
  }
  const std::string verb = args.positional()[0];
  if (verb != "scan" && verb != "enable" && verb != "drive" && verb != "dump") {
    throw tools::UsageError("unknown subcommand \"" + verb + "\"");
  }
  const std::string iface = args.required("iface");
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  auto bus = hal::SocketCanBus::open(iface);
  if (!bus.ok()) {
    std::cerr << "amr can: " << bus.error().message << "\n";
    return 1;
  }
  if (verb == "dump")
    return dump(**bus, args);
  if (verb == "scan") {
    std::vector<std::string> all;
    for (int i = 1; i <= 127; ++i)
      all.push_back(std::to_string(i));
    return scan(**bus, parse_nodes(args, all));
  }
  const auto nodes = parse_nodes(args, {"1", "2"});
  if (nodes.size() > firmware_if::kMaxWheelModules) {
    throw tools::UsageError("--nodes: at most 8 modules");
  }
  return drive(**bus, args, nodes, verb == "drive");
}

}  // namespace

AMR_REGISTER_COMMAND(can, "scan / enable / drive / dump CiA 402 wheel modules on SocketCAN", kUsage,
                     run_can);
