#include "amr/firmware_if/emulator/wheel_module_emulator.hpp"

#include <algorithm>
#include <cmath>

namespace amr::firmware_if::emulator {

using canopen::NmtState;
using cia402::State;
using core::Nanoseconds;
namespace abort_code = canopen::sdo_abort;

namespace {
constexpr std::uint32_t kCobInvalid = 0x80000000u;
constexpr std::uint16_t kEmcyHeartbeat = 0x8130;
constexpr std::uint16_t kEmcyRpdoTimeout = 0x8250;
constexpr std::uint16_t kEmcyOverCurrent = 0x2310;
constexpr std::uint16_t kEmcyEncoder = 0x7305;
constexpr std::uint16_t kRpdoComm[2] = {0x1400, 0x1401};
constexpr std::uint16_t kRpdoMap[2] = {0x1600, 0x1601};
constexpr std::uint16_t kTpdoComm[2] = {0x1800, 0x1801};
constexpr std::uint16_t kTpdoMap[2] = {0x1A00, 0x1A01};

Nanoseconds ms(std::uint32_t v) {
  return std::chrono::milliseconds(v);
}
}  // namespace

WheelModuleEmulator::WheelModuleEmulator(hal::CanBus& bus, EmulatorConfig config)
    : bus_(bus), config_(config), od_(config.node_id) {
  publish();
}

void WheelModuleEmulator::power_on(Nanoseconds now) noexcept {
  od_.reset(false);
  powered_ = true;
  state_ = State::switch_on_disabled;  // transition 1 happens by itself after self-test
  velocity_ = ramp_velocity_ = 0.0;
  last_step_ = now;
  enter_pre_operational(now);
  publish();
}

void WheelModuleEmulator::enter_pre_operational(Nanoseconds now) noexcept {
  (void)bus_.send(canopen::encode_heartbeat(config_.node_id, NmtState::boot_up));
  nmt_ = NmtState::pre_operational;
  next_heartbeat_ = now + ms(od_.get(0x1017, 0));
  consumer_armed_ = consumer_expired_ = false;
  rpdo_armed_ = rpdo_expired_ = false;
  rpdo_pending_ = {false, false};
}

void WheelModuleEmulator::inject_fault(InjectedFault fault) noexcept {
  pending_faults_.fetch_or(1u << static_cast<unsigned>(fault), std::memory_order_acq_rel);
}

void WheelModuleEmulator::clear_fault_condition() noexcept {
  clear_condition_.store(true, std::memory_order_release);
}

void WheelModuleEmulator::run(const core::Clock& clock, const std::atomic<bool>& stop,
                              Nanoseconds period) {
  power_on(clock.now());
  Nanoseconds next = clock.now();
  while (!stop.load(std::memory_order_acquire)) {
    next += period;
    hal::CanFrame f;
    // Wait for traffic until the next tick so SYNC and SDO are answered within ~a frame time.
    while (clock.now() < next) {
      const Nanoseconds left = next - clock.now();
      if (bus_.receive(f, left) != hal::ReceiveStatus::frame) {
        break;
      }
      handle(f, clock.now());
    }
    step(clock.now());
    if (clock.now() > next + 10 * period) {
      next = clock.now();  // we were descheduled: do not try to catch up
    }
  }
}

void WheelModuleEmulator::step(Nanoseconds now) noexcept {
  if (!powered_) {
    return;
  }
  hal::CanFrame f;
  while (bus_.receive(f, Nanoseconds{0}) == hal::ReceiveStatus::frame) {
    handle(f, now);
  }
  if (clear_condition_.exchange(false, std::memory_order_acq_rel)) {
    fault_condition_ = false;
  }
  const std::uint32_t faults = pending_faults_.exchange(0, std::memory_order_acq_rel);
  if ((faults & (1u << static_cast<unsigned>(InjectedFault::over_current))) != 0) {
    enter_fault(kEmcyOverCurrent, 0x03);  // generic + current
  }
  if ((faults & (1u << static_cast<unsigned>(InjectedFault::encoder_error))) != 0) {
    fault_condition_ = true;
    enter_fault(kEmcyEncoder, 0x21);  // generic + device profile specific
  }

  // Heartbeat consumer: armed by the first heartbeat of the configured producer.
  const std::uint32_t consumer = od_.get(0x1016, 1);
  const std::uint32_t consumer_ms = consumer & 0xFFFF;
  if (consumer_armed_ && consumer_ms != 0 && !consumer_expired_ &&
      now - last_master_heartbeat_ > ms(consumer_ms)) {
    consumer_expired_ = true;
    connection_lost(kEmcyHeartbeat);
  }
  // RPDO deadline (0x1400:05 event timer), armed by the first RPDO.
  const std::uint32_t deadline_ms = od_.get(0x1400, 5);
  if (rpdo_armed_ && deadline_ms != 0 && !rpdo_expired_ && nmt_ == NmtState::operational &&
      now - last_rpdo_ > ms(deadline_ms)) {
    rpdo_expired_ = true;
    connection_lost(kEmcyRpdoTimeout);
  }
  // Heartbeat producer.
  const std::uint32_t producer_ms = od_.get(0x1017, 0);
  if (producer_ms != 0 && now >= next_heartbeat_) {
    (void)bus_.send(canopen::encode_heartbeat(config_.node_id, nmt_));
    next_heartbeat_ = std::max(next_heartbeat_ + ms(producer_ms), now);
  }
  const double dt = std::max(0.0, core::to_seconds(now - last_step_));
  last_step_ = now;
  advance_motor(dt);
  update_process_data();
  publish();
}

void WheelModuleEmulator::handle(const hal::CanFrame& f, Nanoseconds now) noexcept {
  if (f.extended) {
    return;
  }
  const canopen::CobId cob = canopen::classify(f.id);
  if (cob.function == canopen::FunctionCode::nmt) {
    const auto m = canopen::decode_nmt(f);
    if (!m.ok()) {
      ++malformed_;
      return;
    }
    if (m.value.node == 0 || m.value.node == config_.node_id) {
      handle_nmt(m.value, now);
    }
    return;
  }
  if (nmt_ == NmtState::stopped) {
    return;  // only NMT is served while stopped
  }
  const std::uint32_t consumer = od_.get(0x1016, 1);
  if (cob.function == canopen::FunctionCode::heartbeat && cob.node == ((consumer >> 16) & 0x7F) &&
      (consumer & 0xFFFF) != 0) {
    if (canopen::decode_heartbeat(f).ok()) {
      last_master_heartbeat_ = now;
      consumer_armed_ = true;
      consumer_expired_ = false;
    } else {
      ++malformed_;
    }
    return;
  }
  if (cob.function == canopen::FunctionCode::sdo_rx && cob.node == config_.node_id) {
    handle_sdo(f);
    return;
  }
  if (nmt_ != NmtState::operational) {
    return;
  }
  if (f.id == canopen::kSyncCobId) {
    if (canopen::decode_sync(f) == canopen::DecodeError::none) {
      handle_sync(now);
    } else {
      ++malformed_;
    }
    return;
  }
  for (int i = 0; i < 2; ++i) {
    const std::uint32_t cob_id = od_.get(kRpdoComm[i], 1);
    if ((cob_id & kCobInvalid) == 0 && f.id == (cob_id & 0x7FF)) {
      handle_rpdo(i, f, now);
      return;
    }
  }
}

void WheelModuleEmulator::handle_nmt(const canopen::NmtMessage& m, Nanoseconds now) noexcept {
  switch (m.command) {
    case canopen::NmtCommand::start:
      nmt_ = NmtState::operational;
      break;
    case canopen::NmtCommand::stop:
    case canopen::NmtCommand::enter_pre_operational:
      if (state_ == State::operation_enabled) {
        connection_lost(0);  // PDOs stop: do what 0x6007 says, without an EMCY
      }
      nmt_ = m.command == canopen::NmtCommand::stop ? NmtState::stopped : NmtState::pre_operational;
      break;
    case canopen::NmtCommand::reset_node:
      od_.reset(false);
      state_ = State::switch_on_disabled;
      last_controlword_ = 0;
      fault_condition_ = false;
      enter_pre_operational(now);
      break;
    case canopen::NmtCommand::reset_communication:
      od_.reset(true);
      enter_pre_operational(now);
      break;
  }
}

std::uint32_t WheelModuleEmulator::check_write(const OdEntry& e, std::uint32_t v) const noexcept {
  const std::uint16_t idx = e.index;
  auto disabled = [&](std::uint16_t comm) { return (od_.get(comm, 1) & kCobInvalid) != 0; };
  if ((idx == 0x1600 || idx == 0x1601 || idx == 0x1A00 || idx == 0x1A01) && e.subindex >= 1) {
    const std::uint16_t comm = static_cast<std::uint16_t>(idx == 0x1600   ? 0x1400
                                                          : idx == 0x1601 ? 0x1401
                                                          : idx == 0x1A00 ? 0x1800
                                                                          : 0x1801);
    if (od_.get(idx, 0) != 0 || !disabled(comm))
      return abort_code::kDeviceState;
    if (v == 0)
      return 0;
    const OdEntry* target =
        od_.find(static_cast<std::uint16_t>(v >> 16), static_cast<std::uint8_t>((v >> 8) & 0xFF));
    if (target == nullptr || !target->mappable || target->size * 8u != (v & 0xFF)) {
      return abort_code::kNotMappable;
    }
    return 0;
  }
  if ((idx == 0x1600 || idx == 0x1601 || idx == 0x1A00 || idx == 0x1A01) && e.subindex == 0) {
    const std::uint16_t comm = static_cast<std::uint16_t>(idx == 0x1600   ? 0x1400
                                                          : idx == 0x1601 ? 0x1401
                                                          : idx == 0x1A00 ? 0x1800
                                                                          : 0x1801);
    if (!disabled(comm))
      return abort_code::kDeviceState;
    if (v > 4 || od_.find(idx, static_cast<std::uint8_t>(v == 0 ? 0 : v)) == nullptr) {
      return abort_code::kValueRange;
    }
    unsigned bits = 0;
    for (std::uint8_t s = 1; s <= v; ++s)
      bits += od_.get(idx, s) & 0xFF;
    if (bits > 64)
      return abort_code::kPdoTooLong;
    return 0;
  }
  if (idx == cia402::kModesOfOperation &&
      static_cast<std::int8_t>(v) != cia402::kModeProfileVelocity && v != 0) {
    return abort_code::kValueRange;  // profile velocity only
  }
  if (idx == cia402::kAbortConnectionOption && static_cast<std::int16_t>(v) > 3) {
    return abort_code::kValueRange;
  }
  if ((idx == 0x1400 || idx == 0x1401 || idx == 0x1800 || idx == 0x1801) && e.subindex == 2 &&
      v > 240 && v != 0xFE && v != 0xFF) {
    return abort_code::kValueRange;
  }
  return 0;
}

void WheelModuleEmulator::after_write(std::uint16_t index, std::uint8_t sub) noexcept {
  if (index == cia402::kControlword) {
    apply_controlword(static_cast<std::uint16_t>(od_.get(index, sub)));
  } else if (index == 0x1017) {
    next_heartbeat_ = last_step_;
  } else if (index == 0x1016) {
    consumer_armed_ = consumer_expired_ = false;
  } else if (index == cia402::kModesOfOperation) {
    od_.set(cia402::kModesOfOperationDisplay, 0, od_.get(index, 0));
  }
}

void WheelModuleEmulator::handle_sdo(const hal::CanFrame& f) noexcept {
  const auto req = canopen::decode_sdo_request(f);
  const std::uint8_t n = config_.node_id;
  if (!req.ok()) {
    ++malformed_;
    if (req.error != canopen::DecodeError::wrong_dlc) {
      (void)bus_.send(canopen::encode_sdo_abort(n, req.value.index, req.value.subindex,
                                                abort_code::kBadCommand, true));
    }
    return;
  }
  const canopen::Sdo& s = req.value;
  if (s.kind == canopen::SdoKind::abort) {
    return;  // nothing in flight on an expedited server
  }
  OdEntry* e = od_.find(s.index, s.subindex);
  auto abort = [&](std::uint32_t code) {
    (void)bus_.send(canopen::encode_sdo_abort(n, s.index, s.subindex, code, true));
  };
  if (e == nullptr) {
    abort(od_.has_index(s.index) ? abort_code::kNoSubindex : abort_code::kNoObject);
    return;
  }
  if (s.kind == canopen::SdoKind::upload) {
    if (e->access == Access::wo) {
      abort(abort_code::kWriteOnly);
      return;
    }
    (void)bus_.send(canopen::encode_sdo_upload_response(n, s.index, s.subindex, e->value, e->size));
    return;
  }
  if (e->access == Access::ro || e->access == Access::constant) {
    abort(abort_code::kReadOnly);
    return;
  }
  // Expedited downloads that indicate a size must match the object's; "size not indicated"
  // (0x22) is accepted and truncated as CiA 301 allows.
  const bool indicated = (f.data[0] & 0x01) != 0;
  if (indicated && s.size != e->size) {
    abort(abort_code::kLengthMismatch);
    return;
  }
  const std::uint32_t value = e->size >= 4 ? s.value : s.value & ((1u << (8 * e->size)) - 1u);
  if (const std::uint32_t code = check_write(*e, value); code != 0) {
    abort(code);
    return;
  }
  e->value = value;
  after_write(s.index, s.subindex);
  (void)bus_.send(canopen::encode_sdo_download_response(n, s.index, s.subindex));
}

canopen::PdoMapping WheelModuleEmulator::mapping(std::uint16_t map_index) const noexcept {
  canopen::PdoMapping m;
  m.count = static_cast<std::uint8_t>(std::min<std::uint32_t>(od_.get(map_index, 0), 4));
  for (std::uint8_t i = 0; i < m.count; ++i) {
    m.entries[i] = od_.get(map_index, static_cast<std::uint8_t>(i + 1));
  }
  return m;
}

bool WheelModuleEmulator::pdo_valid(std::uint16_t comm_index) const noexcept {
  return (od_.get(comm_index, 1) & kCobInvalid) == 0;
}

void WheelModuleEmulator::handle_rpdo(int which, const hal::CanFrame& f, Nanoseconds now) noexcept {
  const canopen::PdoMapping m = mapping(kRpdoMap[which]);
  const auto bits = m.total_bits();
  if (!bits.ok() || f.rtr || f.dlc < bits.value / 8) {
    ++malformed_;  // CiA 301: a too-short RPDO is not processed
    return;
  }
  if (which == 0) {
    last_rpdo_ = now;
    rpdo_armed_ = true;
    rpdo_expired_ = false;
  }
  const std::uint32_t type = od_.get(kRpdoComm[which], 2);
  latched_rpdo_[static_cast<std::size_t>(which)] = f;
  if (type <= 240) {
    rpdo_pending_[static_cast<std::size_t>(which)] = true;  // actuated at the next SYNC
  } else {
    apply_rpdo(which);
  }
}

void WheelModuleEmulator::apply_rpdo(int which) noexcept {
  const canopen::PdoMapping m = mapping(kRpdoMap[which]);
  hal::CanFrame f = latched_rpdo_[static_cast<std::size_t>(which)];
  f.dlc = static_cast<std::uint8_t>(m.total_bits().value / 8);  // extra bytes are ignored
  std::array<std::uint32_t, 8> values{};
  if (canopen::unpack_pdo(m, f, std::span<std::uint32_t>(values.data(), m.count)) !=
      canopen::DecodeError::none) {
    ++malformed_;
    return;
  }
  for (std::uint8_t i = 0; i < m.count; ++i) {
    const auto index = static_cast<std::uint16_t>(m.entries[i] >> 16);
    const auto sub = static_cast<std::uint8_t>((m.entries[i] >> 8) & 0xFF);
    od_.set(index, sub, values[i]);
    after_write(index, sub);
  }
}

void WheelModuleEmulator::handle_sync(Nanoseconds now) noexcept {
  (void)now;
  ++sync_count_;
  for (int i = 0; i < 2; ++i) {
    if (rpdo_pending_[static_cast<std::size_t>(i)]) {
      rpdo_pending_[static_cast<std::size_t>(i)] = false;
      apply_rpdo(i);
    }
  }
  update_process_data();
  for (int i = 0; i < 2; ++i) {
    const std::uint32_t type = od_.get(kTpdoComm[i], 2);
    if (pdo_valid(kTpdoComm[i]) && type >= 1 && type <= 240 && sync_count_ % type == 0) {
      send_tpdo(i);
    }
  }
}

void WheelModuleEmulator::send_tpdo(int which) noexcept {
  const canopen::PdoMapping m = mapping(kTpdoMap[which]);
  std::array<std::uint32_t, 8> values{};
  for (std::uint8_t i = 0; i < m.count; ++i) {
    values[i] = od_.get(static_cast<std::uint16_t>(m.entries[i] >> 16),
                        static_cast<std::uint8_t>((m.entries[i] >> 8) & 0xFF));
  }
  hal::CanFrame f;
  f.id = od_.get(kTpdoComm[which], 1) & 0x7FF;
  if (canopen::pack_pdo(m, std::span<const std::uint32_t>(values.data(), m.count), f) ==
      canopen::DecodeError::none) {
    (void)bus_.send(f);
  }
}

void WheelModuleEmulator::apply_controlword(std::uint16_t cw) noexcept {
  const bool edge =
      (cw & cia402::kCwFaultReset) != 0 && (last_controlword_ & cia402::kCwFaultReset) == 0;
  last_controlword_ = cw;
  using cia402::Command;
  const Command c = cia402::decode_controlword(cw, edge);
  switch (state_) {
    case State::not_ready_to_switch_on:
    case State::fault_reaction_active:
      break;
    case State::fault:
      if (c == Command::fault_reset && !fault_condition_) {
        state_ = State::switch_on_disabled;
        od_.set(cia402::kErrorCode, 0, 0);
        od_.set(0x1001, 0, 0);
        send_emcy(0x0000, 0);  // error reset
      }
      break;
    case State::switch_on_disabled:
      if (c == Command::shutdown)
        state_ = State::ready_to_switch_on;
      break;
    case State::ready_to_switch_on:
      if (c == Command::switch_on)
        state_ = State::switched_on;
      if (c == Command::disable_voltage || c == Command::quick_stop)
        state_ = State::switch_on_disabled;
      break;
    case State::switched_on:
      if (c == Command::enable_operation)
        state_ = State::operation_enabled;
      if (c == Command::shutdown)
        state_ = State::ready_to_switch_on;
      if (c == Command::disable_voltage || c == Command::quick_stop)
        state_ = State::switch_on_disabled;
      break;
    case State::operation_enabled:
      if (c == Command::switch_on)
        state_ = State::switched_on;
      if (c == Command::shutdown)
        state_ = State::ready_to_switch_on;
      if (c == Command::disable_voltage)
        state_ = State::switch_on_disabled;
      if (c == Command::quick_stop)
        state_ = State::quick_stop_active;
      break;
    case State::quick_stop_active:
      if (c == Command::enable_operation)
        state_ = State::operation_enabled;
      if (c == Command::disable_voltage)
        state_ = State::switch_on_disabled;
      break;
  }
}

void WheelModuleEmulator::connection_lost(std::uint16_t emcy_code) noexcept {
  const auto option = static_cast<std::int16_t>(od_.get(cia402::kAbortConnectionOption, 0));
  const bool enabled = state_ == State::operation_enabled;
  if (emcy_code != 0 && option != 1) {
    send_emcy(emcy_code, 0x11);  // generic + communication
  }
  if (!enabled && option != 1) {
    return;
  }
  switch (option) {
    case 1:
      enter_fault(emcy_code == 0 ? kEmcyHeartbeat : emcy_code, 0x11);
      break;
    case 2:
      state_ = State::switch_on_disabled;
      break;
    case 3:
      state_ = State::quick_stop_active;
      break;
    default:
      break;
  }
}

void WheelModuleEmulator::enter_fault(std::uint16_t code, std::uint8_t error_register) noexcept {
  if (state_ == State::fault || state_ == State::fault_reaction_active) {
    return;
  }
  od_.set(cia402::kErrorCode, 0, code);
  od_.set(0x1001, 0, error_register);
  send_emcy(code, error_register);
  state_ = State::fault_reaction_active;
}

void WheelModuleEmulator::send_emcy(std::uint16_t code, std::uint8_t error_register) noexcept {
  canopen::Emcy e;
  e.node = config_.node_id;
  e.error_code = code;
  e.error_register = error_register;
  (void)bus_.send(canopen::encode_emcy(e));
}

void WheelModuleEmulator::advance_motor(double dt) noexcept {
  if (dt <= 0.0) {
    return;
  }
  const bool enabled = state_ == State::operation_enabled;
  const bool stopping =
      state_ == State::quick_stop_active || state_ == State::fault_reaction_active;
  double target = 0.0;
  double rate = 0.0;
  if (enabled && nmt_ == NmtState::operational) {
    target = static_cast<double>(static_cast<std::int32_t>(od_.get(cia402::kTargetVelocity, 0)));
    const bool speeding_up =
        std::abs(target) > std::abs(ramp_velocity_) && (target * ramp_velocity_ >= 0.0);
    rate = static_cast<double>(
        od_.get(speeding_up ? cia402::kProfileAcceleration : cia402::kProfileDeceleration, 0));
  } else if (stopping || enabled) {
    rate = static_cast<double>(od_.get(cia402::kQuickStopDeceleration, 0));
  } else {
    // Power stage off: the wheel coasts down; modelled as the quick-stop ramp for determinism.
    rate = static_cast<double>(od_.get(cia402::kQuickStopDeceleration, 0));
  }
  const double step = rate * dt;
  ramp_velocity_ += std::clamp(target - ramp_velocity_, -step, step);
  const double alpha = 1.0 - std::exp(-dt / std::max(config_.motor_time_constant_s, 1e-6));
  velocity_ += (ramp_velocity_ - velocity_) * alpha;
  if (std::abs(velocity_) < 0.5 && ramp_velocity_ == 0.0) {  // below 0x606C resolution
    velocity_ = 0.0;
  }
  if (!fault_condition_) {  // a broken encoder stops counting
    position_ += velocity_ * config_.counts_per_s_per_velocity_unit * dt;
    position_ = std::fmod(position_, 4294967296.0);
  }
  if (state_ == State::fault_reaction_active && ramp_velocity_ == 0.0) {
    state_ = State::fault;
  }
}

void WheelModuleEmulator::update_process_data() noexcept {
  const auto target = static_cast<std::int32_t>(od_.get(cia402::kTargetVelocity, 0));
  std::uint16_t sw =
      static_cast<std::uint16_t>(cia402::statusword_bits(state_) | cia402::kSwRemote);
  if (state_ != State::switch_on_disabled && state_ != State::not_ready_to_switch_on &&
      state_ != State::fault) {
    sw |= cia402::kSwVoltageEnabled;
  }
  if (state_ == State::operation_enabled && std::abs(velocity_ - target) < 1.0) {
    sw |= cia402::kSwTargetReached;
  }
  od_.set(cia402::kStatusword, 0, sw);
  od_.set(cia402::kVelocityActual, 0,
          static_cast<std::uint32_t>(static_cast<std::int32_t>(std::lround(velocity_))));
  const double wrapped = position_ < 0 ? position_ + 4294967296.0 : position_;
  od_.set(cia402::kPositionActual, 0,
          static_cast<std::uint32_t>(static_cast<std::uint64_t>(wrapped)));
}

void WheelModuleEmulator::publish() noexcept {
  EmulatorSnapshot s;
  s.nmt = nmt_;
  s.state = state_;
  s.statusword = static_cast<std::uint16_t>(od_.get(cia402::kStatusword, 0));
  s.controlword = last_controlword_;
  s.target_velocity = static_cast<std::int32_t>(od_.get(cia402::kTargetVelocity, 0));
  s.velocity = velocity_;
  s.position_counts = static_cast<std::int32_t>(od_.get(cia402::kPositionActual, 0));
  s.error_code = static_cast<std::uint16_t>(od_.get(cia402::kErrorCode, 0));
  s.heartbeat_consumer_expired = consumer_expired_;
  s.rpdo_deadline_expired = rpdo_expired_;
  s.sync_count = sync_count_;
  s.malformed_frames = malformed_;
  published_.write(s);
}

}  // namespace amr::firmware_if::emulator
