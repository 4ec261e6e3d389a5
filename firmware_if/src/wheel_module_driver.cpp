#include "amr/firmware_if/wheel_module_driver.hpp"

#include <algorithm>
#include <cstdio>
#include <string>

namespace amr::firmware_if {

using canopen::FunctionCode;
using canopen::NmtState;
using cia402::State;
using core::Nanoseconds;

namespace {

constexpr std::uint32_t kCobInvalid = 0x80000000u;

std::string hex(std::uint32_t v, int width) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*X", width, v);
  return buf;
}

std::string seconds(Nanoseconds t) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g s", core::to_seconds(t));
  return buf;
}

}  // namespace

DriverConfig DriverConfig::from_config(const config::CanConfig& c) {
  DriverConfig d;
  d.nodes = {c.left_node_id, c.right_node_id};
  d.node_count = 2;
  d.heartbeat_producer_ms = c.heartbeat_producer_ms;
  d.heartbeat_consumer_ms = c.heartbeat_consumer_ms;
  d.boot_timeout = core::from_seconds(c.boot_timeout_s);
  d.sdo_timeout = core::from_seconds(c.sdo_timeout_s);
  d.profile_acceleration = c.profile_acceleration;
  d.profile_deceleration = c.profile_deceleration;
  d.abort_connection_option = c.abort_connection_option;
  return d;
}

std::string_view to_string(ModuleFault f) noexcept {
  switch (f) {
    case ModuleFault::none:
      return "none";
    case ModuleFault::heartbeat_lost:
      return "heartbeat lost";
    case ModuleFault::rebooted:
      return "module rebooted";
    case ModuleFault::emcy:
      return "EMCY";
    case ModuleFault::drive_fault:
      return "drive fault";
  }
  return "unknown";
}

std::string_view to_string(CycleStatus s) noexcept {
  switch (s) {
    case CycleStatus::ok:
      return "ok";
    case CycleStatus::degraded:
      return "degraded (TPDO missed)";
    case CycleStatus::stopped:
      return "stopped";
    case CycleStatus::bus_off:
      return "bus-off";
    case CycleStatus::not_booted:
      return "not booted";
  }
  return "unknown";
}

WheelModuleDriver::WheelModuleDriver(hal::CanBus& bus, const core::Clock& clock,
                                     DriverConfig config)
    : bus_(bus), clock_(clock), config_(config) {
  if (config_.node_count > kMaxWheelModules) {
    config_.node_count = kMaxWheelModules;
  }
  for (std::size_t i = 0; i < config_.node_count; ++i) {
    modules_[i].node = config_.nodes[i];
    sdo_plan_size_[i] = build_sdo_plan(config_.nodes[i], sdo_plan_[i]);
  }
}

std::size_t WheelModuleDriver::build_sdo_plan(std::uint8_t node,
                                              std::span<SdoWrite> out) const noexcept {
  using canopen::mapping_entry;
  const std::uint32_t n = node;
  const SdoWrite plan[] = {
      {0x1017, 0, config_.heartbeat_producer_ms, 2},
      {0x1016, 1, (std::uint32_t{config_.master_node_id} << 16) | config_.heartbeat_consumer_ms, 4},
      // RPDO1: controlword + target velocity, acted upon at the next SYNC, deadline monitored.
      {0x1400, 1, kCobInvalid | (canopen::kRpdo1Base + n), 4},
      {0x1600, 0, 0, 1},
      {0x1600, 1, mapping_entry(cia402::kControlword, 0, 16), 4},
      {0x1600, 2, mapping_entry(cia402::kTargetVelocity, 0, 32), 4},
      {0x1600, 0, 2, 1},
      {0x1400, 2, 1, 1},
      {0x1400, 5, config_.heartbeat_consumer_ms, 2},
      {0x1400, 1, canopen::kRpdo1Base + n, 4},
      // TPDO1: statusword + position actual on every SYNC.
      {0x1800, 1, kCobInvalid | (canopen::kTpdo1Base + n), 4},
      {0x1A00, 0, 0, 1},
      {0x1A00, 1, mapping_entry(cia402::kStatusword, 0, 16), 4},
      {0x1A00, 2, mapping_entry(cia402::kPositionActual, 0, 32), 4},
      {0x1A00, 0, 2, 1},
      {0x1800, 2, 1, 1},
      {0x1800, 1, canopen::kTpdo1Base + n, 4},
      // TPDO2: velocity actual on every SYNC.
      {0x1801, 1, kCobInvalid | (canopen::kTpdo2Base + n), 4},
      {0x1A01, 0, 0, 1},
      {0x1A01, 1, mapping_entry(cia402::kVelocityActual, 0, 32), 4},
      {0x1A01, 0, 1, 1},
      {0x1801, 2, 1, 1},
      {0x1801, 1, canopen::kTpdo2Base + n, 4},
      // Drive profile: profile velocity mode, ramps, reaction to a lost master.
      {cia402::kModesOfOperation, 0, static_cast<std::uint32_t>(cia402::kModeProfileVelocity), 1},
      {cia402::kProfileAcceleration, 0, config_.profile_acceleration, 4},
      {cia402::kProfileDeceleration, 0, config_.profile_deceleration, 4},
      {cia402::kAbortConnectionOption, 0,
       static_cast<std::uint16_t>(config_.abort_connection_option), 2},
  };
  const std::size_t count = std::min(std::size(plan), out.size());
  std::copy_n(plan, count, out.begin());
  return count;
}

int WheelModuleDriver::index_of(std::uint8_t node) const noexcept {
  for (std::size_t i = 0; i < config_.node_count; ++i) {
    if (config_.nodes[i] == node)
      return static_cast<int>(i);
  }
  return -1;
}

bool WheelModuleDriver::send(const hal::CanFrame& f) noexcept {
  const hal::SendStatus s = bus_.send(f);
  if (s != hal::SendStatus::ok) {
    ++stats_.send_failures;
    return false;
  }
  return true;
}

core::Status WheelModuleDriver::boot() {
  for (;;) {
    const BootProgress p = poll_boot(clock_.now());
    if (p == BootProgress::done)
      return {};
    if (p == BootProgress::failed)
      return boot_error_;
    hal::CanFrame f;
    if (bus_.receive(f, std::chrono::milliseconds(2)) == hal::ReceiveStatus::frame) {
      handle_frame(f, clock_.now());
    }
  }
}

WheelModuleDriver::BootProgress WheelModuleDriver::poll_boot(Nanoseconds now) {
  if (!boot_started_) {
    boot_started_ = true;
    booted_ = false;
    stop_latched_ = false;
    reset_requested_ = false;
    for (std::size_t i = 0; i < config_.node_count; ++i) {
      boot_[i] = BootState{};
      const std::uint8_t node = modules_[i].node;
      modules_[i] = ModuleStatus{};
      modules_[i].node = node;
      command_[i] = 0;
    }
  }
  hal::CanFrame f;
  while (bus_.receive(f, Nanoseconds{0}) == hal::ReceiveStatus::frame) {
    handle_frame(f, now);
  }
  bool all_done = true;
  for (std::size_t i = 0; i < config_.node_count; ++i) {
    if (!boot_module(i, now)) {
      boot_started_ = false;
      return BootProgress::failed;
    }
    all_done = all_done && boot_[i].step == BootStep::done;
  }
  if (!all_done)
    return BootProgress::in_progress;
  boot_started_ = false;
  booted_ = true;
  next_master_heartbeat_ = now;
  for (std::size_t i = 0; i < config_.node_count; ++i) {
    modules_[i].last_heartbeat = now;
  }
  return BootProgress::done;
}

bool WheelModuleDriver::boot_module(std::size_t i, Nanoseconds now) {
  BootState& b = boot_[i];
  ModuleStatus& m = modules_[i];
  const std::string who = "node " + std::to_string(m.node) + " on " + std::string(bus_.name());
  switch (b.step) {
    case BootStep::reset:
      b.boot_up_seen = false;
      if (!send(canopen::encode_nmt(canopen::NmtCommand::reset_communication, m.node))) {
        boot_error_ = core::make_error(core::ErrorCode::io_error,
                                       who + ": cannot send NMT reset communication (bus " +
                                           std::string(hal::to_string(bus_.state())) + ")");
        return false;
      }
      b.deadline = now + config_.boot_timeout;
      b.step = BootStep::wait_boot_up;
      return true;
    case BootStep::wait_boot_up:
      if (b.boot_up_seen) {
        b.step = BootStep::sdo;
        b.sdo_index = 0;
        b.attempts = 0;
      } else if (now > b.deadline) {
        boot_error_ = core::make_error(
            core::ErrorCode::timeout,
            who + ": no boot-up message (" + hex(0x700 + m.node, 3) + "#00) within " +
                seconds(config_.boot_timeout) +
                " after NMT reset communication; is the module powered and its node id right?");
        return false;
      }
      return true;
    case BootStep::sdo: {
      if (b.sdo_index >= sdo_plan_size_[i]) {
        b.step = BootStep::start;
        return true;
      }
      const SdoWrite& w = sdo_plan_[i][b.sdo_index];
      b.sdo_answered = b.sdo_aborted = false;
      (void)send(canopen::encode_sdo_download(m.node, w.index, w.sub, w.value, w.size));
      b.deadline = now + config_.sdo_timeout;
      b.step = BootStep::wait_sdo;
      return true;
    }
    case BootStep::wait_sdo: {
      const SdoWrite& w = sdo_plan_[i][b.sdo_index];
      const std::string what = who + ": SDO write " + hex(w.index, 4) + ":" +
                               hex(w.sub, 2).substr(2) + " = " + std::to_string(w.value) +
                               " (pre-operational set-up step " + std::to_string(b.sdo_index + 1) +
                               " of " + std::to_string(sdo_plan_size_[i]) + ")";
      if (b.sdo_aborted) {
        boot_error_ =
            core::make_error(core::ErrorCode::state_error,
                             what + " refused: SDO abort " + hex(b.abort_code, 8) + " (" +
                                 std::string(canopen::sdo_abort_name(b.abort_code)) + ")");
        return false;
      }
      if (b.sdo_answered) {
        ++b.sdo_index;
        b.attempts = 0;
        b.step = BootStep::sdo;
        return boot_module(i, now);  // next write at once: boot takes ~2 frame times per write
      }
      if (now > b.deadline) {
        if (b.attempts < config_.sdo_retries) {
          ++b.attempts;
          b.step = BootStep::sdo;
          return true;
        }
        boot_error_ =
            core::make_error(core::ErrorCode::timeout,
                             what + ": no answer within " + seconds(config_.sdo_timeout) + " (" +
                                 std::to_string(config_.sdo_retries + 1) + " attempts)");
        return false;
      }
      return true;
    }
    case BootStep::start:
      (void)send(canopen::encode_nmt(canopen::NmtCommand::start, m.node));
      m.nmt = NmtState::pre_operational;
      b.deadline = now + config_.boot_timeout;
      b.step = BootStep::wait_operational;
      return true;
    case BootStep::wait_operational:
      if (m.nmt == NmtState::operational) {
        b.step = BootStep::done;
      } else if (now > b.deadline) {
        boot_error_ = core::make_error(
            core::ErrorCode::timeout,
            who + ": no heartbeat reporting operational within " + seconds(config_.boot_timeout) +
                " after NMT start (last NMT state " + std::string(canopen::to_string(m.nmt)) + ")");
        return false;
      }
      return true;
    case BootStep::done:
      return true;
  }
  return true;
}

void WheelModuleDriver::set_velocity(std::size_t index, std::int32_t velocity) noexcept {
  if (index < config_.node_count)
    command_[index] = velocity;
}

void WheelModuleDriver::quick_stop(bool on) noexcept {
  quick_stop_ = on;
  if (on)
    command_.fill(0);
}

void WheelModuleDriver::set_disabled(bool on) noexcept {
  disabled_ = on;
  if (on)
    command_.fill(0);
}

bool WheelModuleDriver::all_disabled() const noexcept {
  for (std::size_t i = 0; i < config_.node_count; ++i) {
    const State s = modules_[i].state;
    if (!modules_[i].lost && (s == State::operation_enabled || s == State::quick_stop_active))
      return false;
  }
  return true;
}

void WheelModuleDriver::latch_stop() noexcept {
  stop_latched_ = true;
  command_.fill(0);  // no stale command survives a stop: the caller must command again
}

bool WheelModuleDriver::fault_reset() noexcept {
  for (std::size_t i = 0; i < config_.node_count; ++i) {
    if (modules_[i].lost)
      return false;
  }
  reset_requested_ = true;
  return true;
}

bool WheelModuleDriver::all_enabled() const noexcept {
  if (!booted_)
    return false;
  for (std::size_t i = 0; i < config_.node_count; ++i) {
    if (modules_[i].lost || modules_[i].state != State::operation_enabled)
      return false;
  }
  return true;
}

std::uint16_t WheelModuleDriver::next_controlword(std::size_t i) const noexcept {
  const ModuleStatus& m = modules_[i];
  const bool hold = stop_latched_ || quick_stop_;
  if (disabled_ && m.state != State::fault && m.state != State::fault_reaction_active) {
    return m.state == State::quick_stop_active ? cia402::kCwDisableVoltage : cia402::kCwShutdown;
  }
  switch (m.state) {
    case State::fault:
    case State::fault_reaction_active:
      if (reset_requested_ && m.state == State::fault) {
        // Rising edge on bit 7: alternate 0x00 / 0x80 until the module leaves fault.
        return (m.last_controlword & cia402::kCwFaultReset) != 0 ? cia402::kCwDisableVoltage
                                                                 : cia402::kCwFaultReset;
      }
      return cia402::kCwDisableVoltage;
    case State::operation_enabled:
      return hold ? cia402::kCwQuickStop : cia402::kCwEnableOperation;
    case State::quick_stop_active:
      return hold ? cia402::kCwQuickStop : cia402::kCwEnableOperation;
    case State::switched_on:
      return hold ? cia402::kCwSwitchOn : cia402::kCwEnableOperation;
    case State::ready_to_switch_on:
      return hold ? cia402::kCwShutdown : cia402::kCwSwitchOn;
    case State::switch_on_disabled:
    case State::not_ready_to_switch_on:
      return cia402::kCwShutdown;
  }
  return cia402::kCwShutdown;
}

CycleStatus WheelModuleDriver::cycle() {
  const CycleStatus begin = begin_cycle(clock_.now());
  if (begin == CycleStatus::not_booted || begin == CycleStatus::bus_off)
    return begin;
  const CycleStatus end = end_cycle(clock_.now() + config_.tpdo_deadline);
  return begin == CycleStatus::stopped ? begin : end;
}

CycleStatus WheelModuleDriver::begin_cycle(Nanoseconds now) noexcept {
  if (!booted_)
    return CycleStatus::not_booted;
  ++stats_.cycles;
  // Frames that arrived since the last cycle (late TPDOs, heartbeats, EMCYs).
  hal::CanFrame f;
  while (bus_.receive(f, Nanoseconds{0}) == hal::ReceiveStatus::frame) {
    handle_frame(f, now);
  }
  const Nanoseconds loss_after =
      std::chrono::milliseconds(config_.heartbeat_producer_ms) * config_.heartbeat_loss_periods;
  for (std::size_t i = 0; i < config_.node_count; ++i) {
    ModuleStatus& m = modules_[i];
    if (!m.lost && now - m.last_heartbeat > loss_after) {
      m.lost = true;
      m.fault = ModuleFault::heartbeat_lost;
      m.last_fault_name = "heartbeat lost";
      latch_stop();
    }
  }
  const hal::BusState bus_state = bus_.state();
  if (bus_state == hal::BusState::bus_off || bus_state == hal::BusState::down) {
    return CycleStatus::bus_off;  // nothing queued: the first frames after recovery are fresh
  }
  if (reset_requested_) {
    bool any_fault = false;
    for (std::size_t i = 0; i < config_.node_count; ++i) {
      const State s = modules_[i].state;
      any_fault = any_fault || s == State::fault || s == State::fault_reaction_active;
    }
    if (!any_fault) {
      reset_requested_ = false;
      stop_latched_ = false;
      for (std::size_t i = 0; i < config_.node_count; ++i) {
        modules_[i].fault = ModuleFault::none;
      }
    }
  }
  const bool hold = stop_latched_ || quick_stop_;
  for (std::size_t i = 0; i < config_.node_count; ++i) {
    ModuleStatus& m = modules_[i];
    received_[i] = 0;
    if (m.lost)
      continue;  // never command a module we cannot hear
    const std::uint16_t cw = next_controlword(i);
    const bool drive = !hold && !disabled_ && m.state == State::operation_enabled;
    const std::int32_t target = drive ? command_[i] : 0;
    const std::uint32_t values[] = {cw, static_cast<std::uint32_t>(target)};
    canopen::PdoMapping map;
    map.entries[0] = canopen::mapping_entry(cia402::kControlword, 0, 16);
    map.entries[1] = canopen::mapping_entry(cia402::kTargetVelocity, 0, 32);
    map.count = 2;
    hal::CanFrame rpdo;
    rpdo.id = canopen::kRpdo1Base + m.node;
    (void)canopen::pack_pdo(map, values, rpdo);
    if (send(rpdo)) {
      m.last_controlword = cw;
      m.commanded_velocity = target;
    }
  }
  (void)send(canopen::encode_sync());
  if (now >= next_master_heartbeat_) {
    (void)send(canopen::encode_heartbeat(config_.master_node_id, NmtState::operational));
    next_master_heartbeat_ += std::chrono::milliseconds(config_.heartbeat_producer_ms);
    if (next_master_heartbeat_ < now)
      next_master_heartbeat_ = now;
  }
  return hold ? CycleStatus::stopped : CycleStatus::ok;
}

CycleStatus WheelModuleDriver::end_cycle(Nanoseconds deadline) noexcept {
  if (!booted_)
    return CycleStatus::not_booted;
  auto complete = [&] {
    for (std::size_t i = 0; i < config_.node_count; ++i) {
      if (!modules_[i].lost && received_[i] != 0x3)
        return false;
    }
    return true;
  };
  hal::CanFrame f;
  while (!complete()) {
    const Nanoseconds left = deadline - clock_.now();
    const hal::ReceiveStatus r = bus_.receive(f, left.count() > 0 ? left : Nanoseconds{0});
    if (r != hal::ReceiveStatus::frame)
      break;
    handle_frame(f, clock_.now());
  }
  bool missed = false;
  for (std::size_t i = 0; i < config_.node_count; ++i) {
    if (!modules_[i].lost && received_[i] != 0x3) {
      ++modules_[i].tpdo_missed;
      ++stats_.tpdo_missed;
      missed = true;
    }
  }
  if (stop_latched_ || quick_stop_)
    return CycleStatus::stopped;
  return missed ? CycleStatus::degraded : CycleStatus::ok;
}

void WheelModuleDriver::handle_frame(const hal::CanFrame& f, Nanoseconds now) noexcept {
  if (f.extended) {
    ++stats_.foreign_frames;
    return;
  }
  const canopen::CobId cob = canopen::classify(f.id);
  const int idx = index_of(cob.node);
  if (idx < 0) {
    ++stats_.foreign_frames;
    return;
  }
  const auto i = static_cast<std::size_t>(idx);
  ModuleStatus& m = modules_[i];
  switch (cob.function) {
    case FunctionCode::heartbeat: {
      const auto hb = canopen::decode_heartbeat(f);
      if (!hb.ok()) {
        ++stats_.malformed_frames;
        return;
      }
      if (hb.value.state == NmtState::boot_up) {
        boot_[i].boot_up_seen = true;
        if (booted_ && !m.lost) {
          m.lost = true;  // it reset behind our back: its configuration is gone
          m.fault = ModuleFault::rebooted;
          m.last_fault_name = "module rebooted (boot-up while operational)";
          latch_stop();
        }
      }
      m.nmt = hb.value.state;
      m.last_heartbeat = now;
      return;
    }
    case FunctionCode::emcy: {
      const auto e = canopen::decode_emcy(f);
      if (!e.ok()) {
        ++stats_.malformed_frames;
        return;
      }
      ++m.emcy_count;
      if (e.value.error_code != 0) {
        m.last_emcy_code = e.value.error_code;
        m.last_fault_name = canopen::emcy_name(e.value.error_code);
        m.fault = ModuleFault::emcy;
        if (booted_)
          latch_stop();
      }
      return;
    }
    case FunctionCode::sdo_tx: {
      const auto r = canopen::decode_sdo_response(f);
      if (!r.ok()) {
        ++stats_.malformed_frames;
        return;
      }
      BootState& b = boot_[i];
      if (b.step != BootStep::wait_sdo)
        return;
      const SdoWrite& w = sdo_plan_[i][b.sdo_index];
      if (r.value.index != w.index || r.value.subindex != w.sub)
        return;  // stale answer
      if (r.value.kind == canopen::SdoKind::abort) {
        ++stats_.sdo_aborts;
        b.sdo_aborted = true;
        b.abort_code = r.value.value;
      } else if (r.value.kind == canopen::SdoKind::download) {
        b.sdo_answered = true;
      }
      return;
    }
    case FunctionCode::tpdo1: {
      if (f.rtr || f.dlc != 6) {
        ++stats_.malformed_frames;
        return;
      }
      m.statusword = static_cast<std::uint16_t>(f.data[0] | (f.data[1] << 8));
      m.position_counts = static_cast<std::int32_t>(static_cast<std::uint32_t>(f.data[2]) |
                                                    (static_cast<std::uint32_t>(f.data[3]) << 8) |
                                                    (static_cast<std::uint32_t>(f.data[4]) << 16) |
                                                    (static_cast<std::uint32_t>(f.data[5]) << 24));
      const State before = m.state;
      m.state = cia402::decode_statusword(m.statusword);
      if (booted_ && m.state == State::fault && before != State::fault &&
          m.fault == ModuleFault::none) {
        m.fault = ModuleFault::drive_fault;
        m.last_fault_name = "drive reports fault";
        latch_stop();
      }
      received_[i] |= 0x1;
      return;
    }
    case FunctionCode::tpdo2: {
      if (f.rtr || f.dlc != 4) {
        ++stats_.malformed_frames;
        return;
      }
      m.velocity = static_cast<std::int32_t>(static_cast<std::uint32_t>(f.data[0]) |
                                             (static_cast<std::uint32_t>(f.data[1]) << 8) |
                                             (static_cast<std::uint32_t>(f.data[2]) << 16) |
                                             (static_cast<std::uint32_t>(f.data[3]) << 24));
      received_[i] |= 0x2;
      return;
    }
    default:
      ++stats_.foreign_frames;  // our own RPDO / SDO request ids echoed by another master
      return;
  }
}

DriverStats WheelModuleDriver::stats() const noexcept {
  DriverStats s = stats_;
  s.bus = bus_.stats();
  return s;
}

}  // namespace amr::firmware_if
