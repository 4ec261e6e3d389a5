// amr latency: how fast cost updates reach the planner, end to end over real Fast DDS, against
// the bare writer / reader floor measured in the same run.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <thread>

#include "amr/comm/dds_ports.hpp"
#include "amr/comm/raw_latency.hpp"
#include "amr/config/comm_config.hpp"
#include "amr/config/costmap_config.hpp"
#include "amr/costmap/costmap_runner.hpp"
#include "amr/costmap/fleet_layer.hpp"
#include "amr/costmap/lane_layer.hpp"
#include "amr/costmap/layered_costmap.hpp"
#include "amr/costmap/map_io.hpp"
#include "amr/costmap/prohibition_layer.hpp"
#include "amr/costmap/region_layer.hpp"
#include "amr/traffic/control_channel.hpp"
#include "amr/traffic/region_client.hpp"
#include "args.hpp"
#include "command_registry.hpp"
#include "latency/amrd_log.hpp"
#include "latency/amrd_side.hpp"
#include "latency/latency_report.hpp"
#include "latency/probe_layout.hpp"
#include "latency/receiver.hpp"
#include "latency/server_process.hpp"

namespace {

namespace fs = std::filesystem;
using namespace amr;
using namespace amr::tools::latency;
using namespace std::chrono_literals;

constexpr const char* kUsage =
    "usage: amr latency --source pose|mask|lane|grant [--count N] [--json] [--csv FILE]\n"
    "                   [--histogram FILE.png] [--out DIR] [--domain D] [--interval-ms MS]\n"
    "                   [--relay-rate HZ] [--relay-cap HZ] [--compose-rate HZ] [--server PATH]\n"
    "                   [--timeout S] [--robot inline|amrd] [--amrd PATH] [--costmap-rt P]\n"
    "\n"
    "Starts a real amr-traffic-server process (local transport profile) and a robot-side\n"
    "participant with a layered costmap, and measures per update the time from the DDS\n"
    "write() to the moment the robot's master costmap snapshot (what the planner reads)\n"
    "contains it:\n"
    "  pose  /<robot>/pose of a second robot participant -> server fleet relay ->\n"
    "        /multi_robot -> fleet layer -> master snapshot (two DDS hops)\n"
    "  mask  /prohibition_mask (server, after `amr ctl reload` of a changed file) ->\n"
    "        prohibition layer -> master snapshot (one hop)\n"
    "  lane  /lane_mask (16-bit) the same way -> lane layer -> master snapshot (one hop)\n"
    "  grant the robot reserves a region on /ticket; from the server's /ticket_reply\n"
    "        (granted) write() -> region client -> region filter layer -> master snapshot\n"
    "        (one hop; the region turns from lethal to free)\n"
    "Then, in the same run, the raw Fast DDS one-way latency of a bare writer / reader pair\n"
    "with the same QoS and payload size (the floor).\n"
    "  --count N          updates to measure (default 100)\n"
    "  --json             print one JSON object (DESIGN.md, Profiling and benchmark output)\n"
    "  --csv FILE         every end-to-end sample [ms], one per line\n"
    "  --histogram FILE   histogram of the samples as a PNG, raw DDS p50 / p99 marked\n"
    "  --out DIR          shorthand for --csv DIR/latency_<source>.csv and\n"
    "                     --histogram DIR/latency_<source>.png\n"
    "  --domain D         DDS domain id (default 0)\n"
    "  --interval-ms MS   mean gap between updates (default 20; each gap is random in\n"
    "                     [0.5, 1.5] x MS plus a random phase over the longest periodic step\n"
    "                     of the path, so updates meet the relay and costmap ticks at every\n"
    "                     phase)\n"
    "  --relay-rate HZ    the server's relay_rate_hz heartbeat (default 10, as\n"
    "                     config/traffic.yaml); new poses are relayed at once regardless\n"
    "  --relay-cap HZ     the server's relay_max_rate_hz (default 0: no cap)\n"
    "  --compose-rate HZ  the robot costmap's event-driven compose cap (default: the robot\n"
    "                     config default, max_compose_rate_hz)\n"
    "  --server PATH      amr-traffic-server binary (default: next to this amr binary)\n"
    "  --timeout S        give up after S seconds with exit status 3 (default 120)\n"
    "  --robot inline     the receiving robot is a participant in this process feeding one\n"
    "                     costmap layer, composed by the real CostmapRunner (default)\n"
    "  --robot amrd       the receiving robot is a real amrd process (--can virtual --lidar\n"
    "                     none, default robot.yaml but --compose-rate); its snapshots are\n"
    "                     observed through amrd --costmap-probe; grant: an operator release\n"
    "                     (`amr ctl release`) of the region amrd holds, amrd asks again, and\n"
    "                     the clock runs from the server's granting reply\n"
    "  --amrd PATH        amrd binary (default: next to this amr binary)\n"
    "  --costmap-rt P     --robot amrd: costmap.rt_priority P (SCHED_FIFO where permitted),\n"
    "                     the control loop at P + 1 (default 0: both normal scheduling)\n";

// The server child's pid, for the watchdog (which may fire while the run is stuck in DDS).
std::atomic<pid_t> g_server_pid{0};

costmap::MapMetadata mask_metadata(const std::string& image) {
  costmap::MapMetadata m;
  m.image = image;
  m.resolution_m = kResolutionM;
  return m;
}

/// Mask file for update `slot` (kSlots: no block at all): a 10 x 10 cell block at the probe.
core::Status write_mask_file(Source source, const fs::path& dir, int slot) {
  const auto g = window_geometry();
  const bool lane = source == Source::lane;
  core::Grid<std::uint8_t> pixels(g);
  core::Grid<std::uint16_t> lanes(g);
  pixels.fill(costmap::cost_to_pixel(core::kFreeCost));
  lanes.fill(65535);
  if (slot < kSlots) {
    const auto c = g.world_to_cell_unchecked(probe(slot));
    for (int y = c.y - kBlockHalfCells; y < c.y + kBlockHalfCells; ++y) {
      for (int x = c.x - kBlockHalfCells; x < c.x + kBlockHalfCells; ++x) {
        pixels.at({x, y}) = costmap::cost_to_pixel(core::kLethalCost);
        lanes.at({x, y}) = 18000;  // 180 deg: against a robot heading along +x -> lethal
      }
    }
  }
  return lane ? costmap::write_lane_mask(dir / "lane.yaml", mask_metadata("lane.png"), lanes)
              : costmap::write_map(dir / "mask.yaml", mask_metadata("mask.png"), pixels);
}

/// One exclusive region per probe slot: a 0.8 m square around it (the probes are 1.4 m apart).
std::string regions_yaml() {
  std::string out;
  for (int i = 0; i < kSlots; ++i) {
    const auto c = probe(i);
    auto v = [&](double dx, double dy) {
      return "[" + std::to_string(c.x + dx) + ", " + std::to_string(c.y + dy) + "]";
    };
    out += "- {id: " + region_id(i) + ", polygon: [" + v(-0.4, -0.4) + ", " + v(0.4, -0.4) + ", " +
           v(0.4, 0.4) + ", " + v(-0.4, 0.4) + "], margin: 0.2}\n";
  }
  return out;
}

/// A run that does not finish in time (a DDS path that stalled) ends with exit status 3 and a
/// message, instead of hanging its caller; the server child is killed first.
void start_watchdog(double timeout_s) {
  std::thread([timeout_s] {
    std::this_thread::sleep_for(std::chrono::duration<double>(timeout_s));
    std::fprintf(stderr,
                 "amr latency: no result after %.1f s: the measured DDS path stalled (see the "
                 "server log); giving up\n",
                 timeout_s);
    if (const pid_t pid = g_server_pid.load(); pid > 0) {
      ::kill(pid, SIGKILL);
    }
    std::_Exit(3);
  }).detach();
}

struct Measurement {
  std::vector<double> samples_ms;
  // The same samples split where the robot's listener hands the input to its layer: write()
  // -> listener (DDS hops, server) and listener -> snapshot seen (layer, composition, poll).
  std::vector<double> to_listener_ms;
  std::vector<double> to_snapshot_ms;
  std::size_t lost = 0;
  std::size_t payload_bytes = 0;
  int dds_hops = 1;
  comm::Topic like = comm::Topic::pose;
};
/// One sample [ms] from write() (t0) to the snapshot seen (t1), split at the listener.
void record(Measurement& m, std::int64_t t0, std::int64_t t1, std::int64_t input) {
  m.samples_ms.push_back(static_cast<double>(t1 - t0) * 1e-6);
  if (input >= t0 && input <= t1) {
    m.to_listener_ms.push_back(static_cast<double>(input - t0) * 1e-6);
    m.to_snapshot_ms.push_back(static_cast<double>(t1 - input) * 1e-6);
  }
}

/// One update is in flight at a time, so the next one would start at a fixed phase of the
/// periodic parts of the path (the server's relay tick, the costmap's tick and rate cap) and
/// see the same wait every time. A random phase over the longest period makes the samples
/// cover every phase equally, as updates of real robots do.
void pause_between(const Options& o, std::mt19937& rng) {
  const double period_ms =
      1000.0 / std::min({o.relay_rate_hz, o.compose_rate_hz, config::CostmapConfig{}.tick_rate_hz});
  std::uniform_real_distribution<double> gap(0.5 * o.interval_ms, 1.5 * o.interval_ms);
  std::uniform_real_distribution<double> phase(0.0, period_ms);
  std::this_thread::sleep_for(std::chrono::duration<double, std::milli>(gap(rng) + phase(rng)));
}

/// What the server thinks of the robots when an update went missing (alive / LOST).
void report_server_view(const fs::path& socket) {
  auto reply = traffic::control_request(socket, "status", 2000ms);
  std::string text = reply ? *reply : reply.error().message;
  text = text.substr(0, text.find("regions:"));
  std::cerr << "amr latency: an update did not arrive in 3 s; the server says: " << text;
}

Measurement measure_pose(const Options& o, const config::CommConfig& comm, const fs::path& socket,
                         RobotSide& rx) {
  auto tx = comm::make_dds_robot_port(comm, kTxRobot);
  if (!tx) {
    throw std::runtime_error(tx.error().message);
  }
  if (auto s = (*tx)->start({}); !s) {
    throw std::runtime_error(s.error().message);
  }
  auto publish = [&](int slot) {
    const auto p = probe(slot);
    comm::RobotPoseSample pose{kTxRobot, {p.x, p.y, 0.0}, {}, 0.3, wall_ns()};
    const auto t0 = pose.stamp_ns;
    if (auto s = (*tx)->publish_pose(pose); !s) {
      throw std::runtime_error("publishing the pose: " + s.error().message);
    }
    return t0;
  };
  // Warm-up: park the robot until the whole path (discovery, relay, costmap) works.
  const auto warm_deadline = std::chrono::steady_clock::now() + 15s;
  for (;;) {
    publish(kSlots);
    if (rx.wait_for(kSlots, 0, 200ms) >= 0) {
      break;
    }
    if (std::chrono::steady_clock::now() > warm_deadline) {
      throw std::runtime_error("no pose came back through the server's /multi_robot in 15 s");
    }
  }
  Measurement m;
  m.dds_hops = 2;
  m.like = comm::Topic::multi_robot;
  m.payload_bytes = 96;  // one RobotPose / FleetEntry on the wire
  std::mt19937 rng(1);
  int previous = kSlots;
  for (std::size_t i = 0; i < o.count; ++i) {
    pause_between(o, rng);
    const int slot = static_cast<int>(i % kSlots);
    const auto t0 = publish(slot);
    const auto t1 = rx.wait_for(slot, previous, kSampleTimeout);
    if (t1 < 0) {
      ++m.lost;
      report_server_view(socket);
      (void)rx.wait_for(slot, previous, kSampleTimeout);  // resynchronise if it is just late
    } else {
      record(m, t0, t1, rx.input_ns());
    }
    previous = slot;
  }
  return m;
}

Measurement measure_mask(const Options& o, const fs::path& dir, const fs::path& socket,
                         RobotSide& rx) {
  Measurement m;
  const bool lane = o.source == Source::lane;
  m.like = lane ? comm::Topic::lane_mask : comm::Topic::prohibition_mask;
  m.payload_bytes = static_cast<std::size_t>(kGridCells * kGridCells) * (lane ? 2U : 1U);
  // The server published the empty mask at start-up (transient-local): wait until it is in.
  const auto first_deadline = std::chrono::steady_clock::now() + 15s;
  while (rx.last_mask_stamp() < 0) {
    if (std::chrono::steady_clock::now() > first_deadline) {
      throw std::runtime_error("the server's initial mask did not arrive in 15 s");
    }
    std::this_thread::sleep_for(10ms);
  }
  std::mt19937 rng(1);
  int previous = kSlots;
  for (std::size_t i = 0; i < o.count; ++i) {
    pause_between(o, rng);
    const int slot = static_cast<int>(i % kSlots);
    if (auto s = write_mask_file(o.source, dir, slot); !s) {
      throw std::runtime_error(s.error().message);
    }
    // The server reads the file, then stamps the sample (wall clock) and writes it.
    auto reply = traffic::control_request(socket, "reload", 5000ms);
    if (!reply || reply->rfind("ok", 0) != 0) {
      throw std::runtime_error("amr ctl reload failed: " +
                               (reply ? *reply : reply.error().message));
    }
    const auto t1 = rx.wait_for(slot, previous, kSampleTimeout);
    if (t1 < 0) {
      ++m.lost;
      (void)rx.wait_for(slot, previous, kSampleTimeout);
    } else {
      record(m, rx.last_mask_stamp(), t1, rx.input_ns());
    }
    previous = slot;
  }
  return m;
}

/// Grant updates: the robot holds one region at a time. Per update it releases the region it
/// holds (lethal again in the snapshot before the clock starts), waits a random gap, asks for
/// the next one and measures from the server's stamp on the granting reply (taken just before
/// conversion and write()) to the snapshot that shows the region free.
Measurement measure_grant(const Options& o, Receiver& rx) {
  const auto first_deadline = std::chrono::steady_clock::now() + 15s;
  while (!rx.regions_received()) {
    if (std::chrono::steady_clock::now() > first_deadline) {
      throw std::runtime_error("the server's /regions did not arrive in 15 s");
    }
    std::this_thread::sleep_for(10ms);
  }
  // Warm-up (discovery of /ticket and /ticket_reply): hold the last region until granted; a
  // reserve written before the server's reader matched is re-sent by the client's retry.
  int previous = kSlots - 1;
  rx.reserve(previous);
  const auto warm_deadline = std::chrono::steady_clock::now() + 15s;
  while (rx.wait_for(0, previous, 250ms) < 0) {
    if (std::chrono::steady_clock::now() > warm_deadline) {
      throw std::runtime_error("no grant came back on /ticket_reply in 15 s");
    }
    rx.retry();
  }
  Measurement m;
  m.like = comm::Topic::ticket_reply;
  m.payload_bytes = 96;  // one reply (robot id, region id, seq, status) on the wire, ~80 bytes
  std::mt19937 rng(1);
  for (std::size_t i = 0; i < o.count; ++i) {
    const int slot = static_cast<int>(i % kSlots);
    rx.release_all();
    if (rx.wait_for(previous, kSlots, kSampleTimeout) < 0) {  // the parking spot: never a region
      throw std::runtime_error("the release of " + region_id(previous) +
                               " did not reach the snapshot in 3 s");
    }
    pause_between(o, rng);
    const auto stamp_before = rx.grant_stamp(slot);
    rx.reserve(slot);
    const auto t1 = rx.wait_for(previous, slot, kSampleTimeout);
    const auto t0 = rx.grant_stamp(slot);
    if (t1 < 0 || t0 == stamp_before || t0 <= 0) {
      ++m.lost;
      (void)rx.wait_for(previous, slot, kSampleTimeout);
    } else {
      record(m, t0, t1, rx.input_ns());
    }
    previous = slot;
  }
  return m;
}

/// Grant updates on amrd: amrd, parked in region lat_0, holds it. Per update the observer
/// (a second robot) asks for lat_0 and queues; an operator release (`amr ctl release lat_0`,
/// as on a site) hands lat_0 to the observer, and amrd's region client, its centre inside,
/// asks again at once (on the listener thread that got the release) and queues. Once amrd's
/// snapshot shows lat_0 lethal (not measured) and after the random gap, the observer
/// releases; the server grants lat_0 to amrd. Measured from the server's stamp on that
/// granting reply (taken just before conversion and write()) to amrd's first snapshot that
/// shows lat_0 free.
Measurement measure_grant_amrd(const Options& o, const fs::path& socket, AmrdSide& rx) {
  const auto warm_deadline = std::chrono::steady_clock::now() + 20s;
  while (!rx.regions_received() || rx.wait_for(1, 0, 250ms) < 0) {  // lat_1: lethal, lat_0 held
    if (std::chrono::steady_clock::now() > warm_deadline) {
      throw std::runtime_error("amrd did not get region lat_0 in 20 s; its log:\n" + rx.log_tail());
    }
  }
  auto wait_competitor = [&](traffic::GrantState want) {
    const auto deadline = std::chrono::steady_clock::now() + kSampleTimeout;
    while (rx.competitor_state() != want) {
      if (std::chrono::steady_clock::now() > deadline) {
        throw std::runtime_error("the observer's lat_0 ticket did not become " +
                                 std::string(traffic::to_string(want)) + " in 3 s");
      }
      std::this_thread::sleep_for(1ms);
    }
  };
  Measurement m;
  m.like = comm::Topic::ticket_reply;
  m.payload_bytes = 96;
  std::mt19937 rng(1);
  for (std::size_t i = 0; i < o.count; ++i) {
    rx.competitor_reserve();
    wait_competitor(traffic::GrantState::queued);
    auto reply = traffic::control_request(socket, "release " + region_id(0), 5000ms);
    if (!reply || reply->rfind("ok", 0) != 0) {
      throw std::runtime_error("amr ctl release failed: " +
                               (reply ? *reply : reply.error().message));
    }
    wait_competitor(traffic::GrantState::granted);
    if (rx.wait_for(0, kSlots, kSampleTimeout) < 0) {  // the parking spot: never a region
      throw std::runtime_error("amrd's snapshot did not show lat_0 lethal in 3 s");
    }
    pause_between(o, rng);
    const auto stamp_before = rx.grant_stamp();
    rx.competitor_release();
    const auto t1 = rx.wait_for(1, 0, kSampleTimeout);
    std::int64_t t0 = rx.grant_stamp();
    for (int k = 0; k < 100 && t0 == stamp_before; ++k) {  // the observer may see it later
      std::this_thread::sleep_for(1ms);
      t0 = rx.grant_stamp();
    }
    if (t1 < 0 || t0 == stamp_before || t0 <= 0) {
      ++m.lost;
      std::cerr << "amr latency: update " << i << " lost: "
                << (t1 < 0 ? "amrd's snapshot did not show lat_0 free again in 3 s"
                           : "no granting reply to amrd seen")
                << "\n";
      (void)rx.wait_for(1, 0, kSampleTimeout);
    } else {
      record(m, t0, t1, rx.input_ns());
    }
    wait_competitor(traffic::GrantState::outside);
  }
  return m;
}

Options parse(std::span<const std::string> argv) {
  const tools::Args args(
      argv,
      {"source", "count", "csv", "histogram", "out", "domain", "interval-ms", "relay-rate",
       "relay-cap", "compose-rate", "server", "timeout", "robot", "amrd", "costmap-rt"},
      {"json"});
  Options o;
  o.source_name = args.required("source");
  if (o.source_name == "pose") {
    o.source = Source::pose;
  } else if (o.source_name == "mask" || o.source_name == "prohibition") {
    o.source = Source::mask;
    o.source_name = "mask";
  } else if (o.source_name == "lane") {
    o.source = Source::lane;
  } else if (o.source_name == "grant") {
    o.source = Source::grant;
  } else {
    throw tools::UsageError("--source: expected pose, mask, lane or grant, got \"" + o.source_name +
                            "\"");
  }
  const long long count = args.integer_or("count", 100);
  if (count < 1 || count > 1'000'000) {
    throw tools::UsageError("--count: expected 1..1000000");
  }
  o.count = static_cast<std::size_t>(count);
  const long long domain = args.integer_or("domain", 0);
  if (!amr::config::valid_domain_id(domain)) {
    throw tools::UsageError(std::string("--domain: expected ") + amr::config::kDomainIdRange);
  }
  o.domain = static_cast<int>(domain);
  o.interval_ms = args.number_or("interval-ms", o.interval_ms);
  if (!(o.interval_ms >= 0.0 && o.interval_ms <= 10'000.0)) {
    throw tools::UsageError("--interval-ms: expected 0..10000");
  }
  o.relay_rate_hz = args.number_or("relay-rate", o.relay_rate_hz);
  if (!(o.relay_rate_hz > 0.0 && o.relay_rate_hz < 1000.0)) {
    throw tools::UsageError("--relay-rate: expected a number in (0, 1000)");
  }
  o.relay_cap_hz = args.number_or("relay-cap", o.relay_cap_hz);
  if (!(o.relay_cap_hz >= 0.0 && o.relay_cap_hz <= 10'000.0)) {
    throw tools::UsageError("--relay-cap: expected 0 (no cap) .. 10000");
  }
  o.compose_rate_hz = args.number_or("compose-rate", o.compose_rate_hz);
  if (!(o.compose_rate_hz > 0.0 && o.compose_rate_hz <= 10'000.0)) {
    throw tools::UsageError("--compose-rate: expected a number in (0, 10000]");
  }
  o.json = args.flag("json");
  o.timeout_s = args.number_or("timeout", o.timeout_s);
  if (!(o.timeout_s > 0.0)) {
    throw tools::UsageError("--timeout: expected a number of seconds > 0");
  }
  if (const auto out = args.get("out")) {
    fs::create_directories(*out);
    o.csv = fs::path(*out) / ("latency_" + o.source_name + ".csv");
    o.histogram = fs::path(*out) / ("latency_" + o.source_name + ".png");
  }
  if (const auto csv = args.get("csv")) {
    o.csv = *csv;
  }
  if (const auto png = args.get("histogram")) {
    o.histogram = *png;
  }
  o.server = args.get_or(
      "server", (fs::read_symlink("/proc/self/exe").parent_path() / "amr-traffic-server").string());
  if (!fs::exists(o.server)) {
    throw tools::UsageError("--server: " + o.server.string() + " does not exist");
  }
  const std::string robot = args.get_or("robot", "inline");
  if (robot != "inline" && robot != "amrd") {
    throw tools::UsageError("--robot: expected inline or amrd, got \"" + robot + "\"");
  }
  o.amrd_robot = robot == "amrd";
  o.amrd =
      args.get_or("amrd", (fs::read_symlink("/proc/self/exe").parent_path() / "amrd").string());
  const long long costmap_rt = args.integer_or("costmap-rt", 0);
  if (costmap_rt < 0 || costmap_rt > 98) {
    throw tools::UsageError("--costmap-rt: expected 0..98");
  }
  o.costmap_rt = static_cast<int>(costmap_rt);
  if (o.amrd_robot && !fs::exists(o.amrd)) {
    throw tools::UsageError("--amrd: " + o.amrd.string() + " does not exist");
  }
  return o;
}

/// The robots whose poses the server watches from its start (its restart grace waits for
/// each): exactly the ones this run publishes. With amrd in the grant runs that is amrd and
/// the observer; a listed robot that never reports would hold grants back for the whole grace.
std::string watched_robots(const Options& o) {
  if (!o.amrd_robot) {
    return kTxRobot;
  }
  return std::string(kRxRobot) + ", " + (o.source == Source::grant ? kObserver : kTxRobot);
}

/// Waits until the server's restart grace is over (every watched robot reported, or the grace
/// ran out), so that no measured update waits for it.
void wait_until_granting(const fs::path& socket) {
  const auto deadline = std::chrono::steady_clock::now() + 20s;
  for (;;) {
    auto status = traffic::control_request(socket, "status", 1000ms);
    if (status && status->find("restart grace") == std::string::npos) {
      return;
    }
    if (std::chrono::steady_clock::now() > deadline) {
      throw std::runtime_error("the server was still in its restart grace after 20 s: " +
                               (status ? *status : status.error().message));
    }
    std::this_thread::sleep_for(20ms);
  }
}

int run_latency(std::span<const std::string> argv) {
  const Options o = parse(argv);
  start_watchdog(o.timeout_s);
  config::CommConfig comm;
  comm.domain_id = o.domain;
  comm.transport = "local";
  tools::TempFolder dir;
  const fs::path socket = dir.path() / "ctl.sock";
  std::string config = "comm: {domain_id: " + std::to_string(o.domain) +
                       ", transport: local}\nrelay_rate_hz: " + std::to_string(o.relay_rate_hz) +
                       "\nrelay_max_rate_hz: " + std::to_string(o.relay_cap_hz) +
                       "\ncontrol_socket: ctl.sock\nrobots: [" + watched_robots(o) + "]\n";
  if (o.amrd_robot) {
    // amrd starts from the static map: an empty one of the window's size.
    core::Grid<std::uint8_t> free_map(window_geometry());
    free_map.fill(costmap::cost_to_pixel(core::kFreeCost));
    if (auto s = costmap::write_map(dir.path() / "map.yaml", mask_metadata("map.png"), free_map);
        !s) {
      std::cerr << "amr latency: " << s.error().message << "\n";
      return 1;
    }
    config += "map: map.yaml\n";
  }
  if (o.source == Source::grant) {
    std::ofstream(dir.path() / "regions.yaml") << regions_yaml();
    config += "regions: regions.yaml\n";
  } else if (o.source != Source::pose) {
    if (auto s = write_mask_file(o.source, dir.path(), kSlots); !s) {
      std::cerr << "amr latency: " << s.error().message << "\n";
      return 1;
    }
    config += o.source == Source::lane ? "lane_mask: lane.yaml\n" : "prohibition_mask: mask.yaml\n";
  }
  std::ofstream(dir.path() / "traffic.yaml") << config;

  tools::ServerProcess server(o.server, dir.path() / "traffic.yaml", dir.path() / "server.log");
  g_server_pid = server.pid();
  const auto up_deadline = std::chrono::steady_clock::now() + 15s;
  while (!traffic::control_request(socket, "status", 200ms).ok()) {
    if (!server.running() || std::chrono::steady_clock::now() > up_deadline) {
      std::cerr << "amr latency: amr-traffic-server did not come up:\n" << server.log_tail();
      return 1;
    }
    std::this_thread::sleep_for(20ms);
  }

  Measurement m;
  comm::LatencyStats raw;
  try {
    std::unique_ptr<Receiver> inline_rx;
    std::unique_ptr<AmrdSide> amrd_rx;
    RobotSide* rx = nullptr;
    if (o.amrd_robot) {
      amrd_rx = std::make_unique<AmrdSide>(o, comm, dir.path());
      rx = amrd_rx.get();
    } else {
      inline_rx = std::make_unique<Receiver>(o, comm);
      rx = inline_rx.get();
    }
    wait_until_granting(socket);
    switch (o.source) {
      case Source::pose:
        m = measure_pose(o, comm, socket, *rx);
        break;
      case Source::grant:
        m = amrd_rx ? measure_grant_amrd(o, socket, *amrd_rx) : measure_grant(o, *inline_rx);
        break;
      case Source::mask:
      case Source::lane:
        m = measure_mask(o, dir.path(), socket, *rx);
        break;
    }
    // The floor, in the same run with the server still up: a bare pair, same QoS and size.
    auto r = comm::measure_raw_dds_latency(comm, m.like, m.payload_bytes, o.count, 5ms);
    if (!r) {
      throw std::runtime_error("raw DDS probe: " + r.error().message);
    }
    raw = std::move(*r);
  } catch (const std::runtime_error& e) {
    std::cerr << "amr latency: " << e.what() << "\nserver log:\n" << server.log_tail();
    return 1;
  }
  server.stop();
  if (m.samples_ms.empty()) {
    std::cerr << "amr latency: no update reached the costmap snapshot\n";
    return 1;
  }
  const auto e2e = comm::summarize_latency(m.samples_ms);
  if (o.csv) {
    tools::write_csv(*o.csv, m.samples_ms);
  }
  if (o.histogram) {
    tools::write_histogram(*o.histogram,
                           "amr latency --source " + o.source_name + " (" +
                               std::to_string(m.samples_ms.size()) + " samples)",
                           m.samples_ms, raw);
  }
  nlohmann::json j;
  j["source"] = o.source_name;
  j["count"] = o.count;
  j["p50_ms"] = e2e.p50_ms;
  j["p90_ms"] = e2e.p90_ms;
  j["p99_ms"] = e2e.p99_ms;
  j["max_ms"] = e2e.max_ms;
  j["raw_dds"] = {{"p50_ms", raw.p50_ms}, {"p99_ms", raw.p99_ms}, {"max_ms", raw.max_ms}};
  auto stage = [](const std::vector<double>& v) {
    const auto st = comm::summarize_latency(v);
    return nlohmann::json{{"p50_ms", st.p50_ms}, {"p99_ms", st.p99_ms}, {"max_ms", st.max_ms}};
  };
  j["robot"] = o.amrd_robot ? "amrd" : "inline";
  if (o.amrd_robot) {
    j["costmap_rt_priority"] = o.costmap_rt;
  }
  if (!o.amrd_robot) {  // amrd's listener is not observed from outside
    j["stages"] = {{"write_to_listener", stage(m.to_listener_ms)},
                   {"listener_to_snapshot", stage(m.to_snapshot_ms)}};
  }
  j["received"] = m.samples_ms.size();
  j["lost"] = m.lost;
  j["dds_hops"] = m.dds_hops;
  j["payload_bytes"] = m.payload_bytes;
  j["compose_rate_hz"] = o.compose_rate_hz;
  if (o.source == Source::pose) {
    j["relay_rate_hz"] = o.relay_rate_hz;
    j["relay_max_rate_hz"] = o.relay_cap_hz;
  }
  if (o.json) {
    std::cout << j.dump() << "\n";
  } else {
    std::printf("source %s: %zu of %zu updates reached the snapshot (%d DDS hop%s)\n",
                o.source_name.c_str(), m.samples_ms.size(), o.count, m.dds_hops,
                m.dds_hops == 1 ? "" : "s");
    std::printf("%-12s %9s %9s %9s %9s\n", "", "p50 ms", "p90 ms", "p99 ms", "max ms");
    std::printf("%-12s %9.3f %9.3f %9.3f %9.3f\n", "end-to-end", e2e.p50_ms, e2e.p90_ms, e2e.p99_ms,
                e2e.max_ms);
    std::printf("%-12s %9.3f %9.3f %9.3f %9.3f\n", "raw DDS", raw.p50_ms, raw.p90_ms, raw.p99_ms,
                raw.max_ms);
  }
  return m.lost == 0 ? 0 : 1;
}

}  // namespace

AMR_REGISTER_COMMAND(latency, "cost-update latency to the planner's snapshot (vs raw Fast DDS)",
                     kUsage, run_latency);
