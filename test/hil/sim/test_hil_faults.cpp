// The fault campaign (issue 17, label `faults`), in the HIL VM: the multi-process fleet of
// narrow_path (two amrd, the traffic server, the world on vcan0 / vcan1), one fault per test,
// each with what must hold. Figures go to stdout ("fault ...:" lines) for docs/reliability.md.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "amr/firmware_if/canopen.hpp"
#include "amr/firmware_if/cia402.hpp"
#include "amr/hal/socket_can_bus.hpp"
#include "fault_checks.hpp"
#include "server_ticket_log.hpp"
#include "world_only_fleet.hpp"

namespace amr::hil {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

TEST(HilFaults, ServerKilledWhileARegionIsHeldRestartsFromItsJournal) {
  FleetOptions o{"narrow_path", 151, kFaultOverlay, true, false, ""};
  WorldOnlyFleet f(o);
  ASSERT_TRUE(f.start());
  const std::string holder = wait_for_holder_inside(f, "narrow", 240s);
  ASSERT_FALSE(holder.empty()) << f.logs();
  const std::string waiter = other_robot(f, holder);
  const int grants_before = count(f.server().output(), "granted narrow to ");

  // Down for 2 s (within the robots' 3 s participant lease) while the holder drives on.
  f.kill_server();
  const auto t_kill = Clock::now();
  std::this_thread::sleep_for(2s);
  const auto t_restart = Clock::now();
  ASSERT_TRUE(f.restart_server()) << f.logs();
  const double answer_s = seconds_since(t_restart);
  // The journal's grant is back before any robot spoke to the new incarnation.
  const auto restored = f.holder("narrow");
  EXPECT_EQ(restored.value_or("?"), holder) << "holder after the restart\n" << f.logs();

  ASSERT_TRUE(f.wait_run_finished(300s));
  const json m = f.metrics();
  const std::string after = f.server().output();
  const auto grace = after.find("restart grace over after ");
  const double grace_s = grace == std::string::npos ? -1.0 : std::stod(after.substr(grace + 25));
  const auto waiter_grant = grant_time_s(after, "narrow", waiter);
  std::printf(
      "fault server kill -9: %s held narrow, %s waited; down %.2f s, answering %.2f s after the "
      "restart; holder after restart: %s; grace over after %.2f s; %s granted %.2f s after the "
      "restart; grants before %d, after %d; grant order %s; metrics %s\n",
      holder.c_str(), waiter.c_str(), std::chrono::duration<double>(t_restart - t_kill).count(),
      answer_s, restored.value_or("?").c_str(), grace_s, waiter.c_str(),
      waiter_grant.value_or(-1.0), grants_before, count(after, "granted narrow to "),
      json(grant_order(f.server_log(), "narrow")).dump().c_str(), m.dump().c_str());
  // Robots go on: both finish; never two in the region (true poses), in the granted order.
  EXPECT_TRUE(m.at("completed").get<bool>()) << m.dump(2) << f.logs();
  EXPECT_EQ(m.at("collisions").get<int>(), 0) << m.dump(2);
  EXPECT_EQ(m.at("region_violations").get<int>(), 0) << m.dump(2);
  EXPECT_LE(m.at("regions").at("narrow").at("max_occupancy").get<int>(), 1) << m.dump(2);
  EXPECT_EQ(m.at("regions").at("narrow").at("entries"), json::array({holder, waiter})) << m.dump(2);
  EXPECT_EQ(grant_order(f.server_log(), "narrow"), (std::vector<std::string>{holder, waiter}))
      << f.server_log();
  EXPECT_TRUE(waiter_grant.has_value()) << after;
  f.shut_down();
}

/// Frames of one bus as a test sees them, on a thread of its own: the master's last
/// heartbeat and each module's first EMCY with a given code.
class BusWatch {
 public:
  explicit BusWatch(const std::string& iface) : bus_(hal::SocketCanBus::open(iface)) {
    if (bus_.ok()) {
      thread_ = std::thread([this] { run(); });
    }
  }
  ~BusWatch() {
    stop_ = true;
    if (thread_.joinable()) {
      thread_.join();
    }
  }
  bool ok() const { return bus_.ok(); }
  Clock::time_point last_master_heartbeat() const {
    std::lock_guard lock(mutex_);
    return last_hb_;
  }
  std::optional<Clock::time_point> emcy(std::uint8_t node) const {
    std::lock_guard lock(mutex_);
    return node < emcy_.size() ? emcy_[node] : std::nullopt;
  }

 private:
  void run() {
    while (!stop_) {
      hal::CanFrame f;
      if ((*bus_)->receive(f, core::from_seconds(0.05)) != hal::ReceiveStatus::frame) {
        continue;
      }
      const auto now = Clock::now();
      std::lock_guard lock(mutex_);
      if (f.id == 0x77F) {  // the master's heartbeat (WheelModuleDriver master_node_id 0x7F)
        last_hb_ = now;
      } else if (f.id > 0x080 && f.id < 0x080 + emcy_.size()) {
        const auto e = firmware_if::canopen::decode_emcy(f);
        auto& slot = emcy_[f.id - 0x080];
        if (e.ok() && e.value.error_code == 0x8130 && !slot) {  // heartbeat lost
          slot = now;
        }
      }
    }
  }
  core::Result<std::unique_ptr<hal::SocketCanBus>> bus_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  Clock::time_point last_hb_{};
  std::array<std::optional<Clock::time_point>, 3> emcy_{};
};

/// An expedited SDO upload from a module (the test as a second SDO client on the bus).
std::optional<std::uint32_t> sdo_read(hal::SocketCanBus& bus, std::uint8_t node,
                                      std::uint16_t index) {
  namespace co = firmware_if::canopen;
  if (bus.send(co::encode_sdo_upload_request(node, index, 0)) != hal::SendStatus::ok) {
    return std::nullopt;
  }
  const auto until = Clock::now() + 500ms;
  while (Clock::now() < until) {
    hal::CanFrame f;
    if (bus.receive(f, core::from_seconds(0.05)) != hal::ReceiveStatus::frame ||
        f.id != 0x580U + node) {
      continue;
    }
    const auto r = co::decode_sdo_response(f);
    if (r.ok() && r.value.kind == co::SdoKind::upload && r.value.index == index) {
      return r.value.value;
    }
  }
  return std::nullopt;
}

TEST(HilFaults, AmrdKilledInsideARegionStopsItsWheelsAndTheRegionStaysBlocked) {
  FleetOptions o{"narrow_path", 152, kFaultOverlay, false, false, ""};
  WorldOnlyFleet f(o);
  ASSERT_TRUE(f.start());
  BusWatch bus0("vcan0"), bus1("vcan1");
  ASSERT_TRUE(bus0.ok() && bus1.ok());
  const std::string victim = wait_for_holder_inside(f, "narrow", 240s);
  ASSERT_FALSE(victim.empty()) << f.logs();
  const std::string waiter = other_robot(f, victim);
  const std::size_t vi = f.robot_index(victim);
  const BusWatch& watch = f.robot_can(vi) == "vcan0" ? bus0 : bus1;
  const int grants_before = count(f.server().output(), "granted narrow to ");

  f.kill_robot(vi);
  const auto t_kill = Clock::now();
  // The modules' heartbeat consumer: each quick-stops (EMCY 0x8130) at most 3 master
  // heartbeat periods after the master's last heartbeat.
  ASSERT_TRUE(wait_until([&] { return watch.emcy(1) && watch.emcy(2); }, 5s))
      << "no heartbeat-lost EMCY from both modules on " << f.robot_can(vi);
  const auto hb = watch.last_master_heartbeat();
  const double emcy1_ms = std::chrono::duration<double, std::milli>(*watch.emcy(1) - hb).count();
  const double emcy2_ms = std::chrono::duration<double, std::milli>(*watch.emcy(2) - hb).count();
  EXPECT_LE(emcy1_ms, 3 * kHeartbeatMs + 20) << "left module";
  EXPECT_LE(emcy2_ms, 3 * kHeartbeatMs + 20) << "right module";
  // Both wheels at standstill, asked over SDO (velocity actual 0x606C), and out of
  // "operation enabled".
  auto sdo = hal::SocketCanBus::open(f.robot_can(vi));
  ASSERT_TRUE(sdo.ok());
  double still_ms = -1.0;
  ASSERT_TRUE(wait_until(
      [&] {
        for (const std::uint8_t n : {std::uint8_t{1}, std::uint8_t{2}}) {
          const auto v = sdo_read(**sdo, n, firmware_if::cia402::kVelocityActual);
          if (!v || *v != 0) {
            return false;
          }
        }
        still_ms = std::chrono::duration<double, std::milli>(Clock::now() - hb).count();
        return true;
      },
      5s))
      << "the wheels still turn";
  for (const std::uint8_t n : {std::uint8_t{1}, std::uint8_t{2}}) {
    const auto sw = sdo_read(**sdo, n, firmware_if::cia402::kStatusword);
    ASSERT_TRUE(sw.has_value()) << "node " << int{n};
    EXPECT_NE(firmware_if::cia402::decode_statusword(static_cast<std::uint16_t>(*sw)),
              firmware_if::cia402::State::operation_enabled)
        << "node " << int{n};
  }

  // The region stays the dead robot's for 10 s: its last pose is inside; the other waits.
  const core::Region* narrow = f.region("narrow");
  ASSERT_NE(narrow, nullptr);
  int polls = 0;
  const auto blocked_until = Clock::now() + 10s;
  while (Clock::now() < blocked_until) {
    EXPECT_EQ(f.holder("narrow").value_or("?"), victim) << f.logs();
    const auto w = f.robot_status(waiter);
    ASSERT_TRUE(w.has_value());
    EXPECT_FALSE(narrow->contains(w->position)) << waiter << " entered without a grant";
    ++polls;
    std::this_thread::sleep_for(250ms);
  }
  const auto lost = f.robot_status(victim);
  EXPECT_TRUE(lost && !lost->alive) << "the server still has " << victim << " alive";

  // The operator releases it: the waiting robot is granted.
  const auto t_release = Clock::now();
  const auto reply = f.control("release narrow");
  ASSERT_TRUE(reply && reply->rfind("ok", 0) == 0) << reply.value_or("no reply");
  EXPECT_TRUE(wait_until([&] { return f.holder("narrow").value_or("") == waiter; }, 10s))
      << f.logs();
  const double grant_after_release_s = seconds_since(t_release);
  std::printf(
      "fault amrd kill -9: %s killed inside narrow (%s waiting) on %s; EMCY heartbeat-lost "
      "%.0f / %.0f ms after the master's last heartbeat (limit %d); both wheels at 0 %.0f ms "
      "after it; narrow still %s's over %d polls in 10 s; operator release -> %s holder after "
      "%.2f s; grants before %d, after %d; %.1f s from kill to release\n",
      victim.c_str(), waiter.c_str(), f.robot_can(vi).c_str(), emcy1_ms, emcy2_ms, 3 * kHeartbeatMs,
      still_ms, victim.c_str(), polls, waiter.c_str(), grant_after_release_s, grants_before,
      count(f.server().output(), "granted narrow to "),
      std::chrono::duration<double>(t_release - t_kill).count());
  f.shut_down();
}

}  // namespace
}  // namespace amr::hil
