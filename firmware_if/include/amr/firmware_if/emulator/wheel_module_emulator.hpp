#pragma once

#include <atomic>
#include <cstdint>

#include "amr/core/clock.hpp"
#include "amr/core/seqlock.hpp"
#include "amr/firmware_if/canopen.hpp"
#include "amr/firmware_if/cia402.hpp"
#include "amr/firmware_if/emulator/object_dictionary.hpp"
#include "amr/hal/can_bus.hpp"

namespace amr::firmware_if::emulator {

/// Physical parameters of the emulated module.
struct EmulatorConfig {
  std::uint8_t node_id = 1;
  double motor_time_constant_s = 0.01;  ///< first-order lag of the current loop + rotor
  int encoder_counts_per_rev = 4096;    ///< per motor revolution (0x6064 unit)
  /// Encoder counts per second per velocity unit (0x606C / 0x60FF): rpm -> counts_per_rev / 60.
  double counts_per_s_per_velocity_unit = 4096.0 / 60.0;
};

/// Faults the test or the simulator can inject.
enum class InjectedFault : std::uint8_t {
  over_current,   ///< transient: EMCY 0x2310, fault; a fault reset clears it
  encoder_error,  ///< persistent: EMCY 0x7305, fault until clear_fault_condition()
};

/// What an observer on another thread may read (published by step() through a SeqLock).
struct EmulatorSnapshot {
  canopen::NmtState nmt = canopen::NmtState::boot_up;
  cia402::State state = cia402::State::not_ready_to_switch_on;
  std::uint16_t statusword = 0;
  std::uint16_t controlword = 0;
  std::int32_t target_velocity = 0;  ///< velocity unit
  double velocity = 0.0;             ///< velocity unit (0x606C before rounding)
  std::int32_t position_counts = 0;
  std::uint16_t error_code = 0;  ///< 0x603F
  bool heartbeat_consumer_expired = false;
  bool rpdo_deadline_expired = false;
  std::uint64_t sync_count = 0;
  std::uint64_t malformed_frames = 0;
};

/// The wheel module's firmware, emulated: CiA 301 NMT slave with object dictionary, expedited
/// SDO server, SYNC-driven PDOs mapped as the master configures them, heartbeat producer and
/// consumer, RPDO deadline monitoring, EMCY producer; CiA 402 power state machine in profile
/// velocity mode; a first-order motor model with the profile acceleration limit and an encoder.
///
/// It runs on any hal::CanBus. Drive it either by calling step(now) from one thread (lockstep
/// simulation on a SimClock, or a test) or with run() in real time. step() allocates nothing.
class WheelModuleEmulator {
 public:
  WheelModuleEmulator(hal::CanBus& bus, EmulatorConfig config);

  /// Power-on at `now`: initialisation, boot-up message, pre-operational.
  void power_on(core::Nanoseconds now) noexcept;
  /// Handles every frame waiting on the bus, then advances the motor model and the timers
  /// (heartbeat producer / consumer, RPDO deadline, fault reaction) to `now`.
  void step(core::Nanoseconds now) noexcept;
  /// Real-time loop: power_on, then step every `period` until `stop` becomes true. Waits on
  /// the bus for up to one period, so frames are answered promptly.
  void run(const core::Clock& clock, const std::atomic<bool>& stop,
           core::Nanoseconds period = std::chrono::milliseconds(1));

  /// Thread-safe: takes effect at the next step().
  void inject_fault(InjectedFault fault) noexcept;
  /// Thread-safe: a persistent fault condition (encoder) disappears; a fault reset then works.
  void clear_fault_condition() noexcept;

  /// Thread-safe: the latest state published by step().
  EmulatorSnapshot snapshot() const noexcept { return published_.read(); }
  std::uint8_t node_id() const noexcept { return config_.node_id; }
  /// Owning thread only.
  const ObjectDictionary& dictionary() const noexcept { return od_; }

 private:
  void handle(const hal::CanFrame& f, core::Nanoseconds now) noexcept;
  void handle_nmt(const canopen::NmtMessage& m, core::Nanoseconds now) noexcept;
  void handle_sdo(const hal::CanFrame& f) noexcept;
  std::uint32_t check_write(const OdEntry& e, std::uint32_t value) const noexcept;
  void after_write(std::uint16_t index, std::uint8_t sub) noexcept;
  void handle_rpdo(int which, const hal::CanFrame& f, core::Nanoseconds now) noexcept;
  void apply_rpdo(int which) noexcept;
  void handle_sync(core::Nanoseconds now) noexcept;
  void send_tpdo(int which) noexcept;
  void apply_controlword(std::uint16_t cw) noexcept;
  void connection_lost(std::uint16_t emcy_code) noexcept;
  void enter_fault(std::uint16_t emcy_code, std::uint8_t error_register) noexcept;
  void send_emcy(std::uint16_t code, std::uint8_t error_register) noexcept;
  void advance_motor(double dt_s) noexcept;
  void update_process_data() noexcept;
  void enter_pre_operational(core::Nanoseconds now) noexcept;
  void publish() noexcept;
  canopen::PdoMapping mapping(std::uint16_t map_index) const noexcept;
  bool pdo_valid(std::uint16_t comm_index) const noexcept;

  hal::CanBus& bus_;
  EmulatorConfig config_;
  ObjectDictionary od_;
  canopen::NmtState nmt_ = canopen::NmtState::boot_up;
  bool powered_ = false;
  cia402::State state_ = cia402::State::not_ready_to_switch_on;
  std::uint16_t last_controlword_ = 0;
  core::Nanoseconds last_step_{0};
  core::Nanoseconds next_heartbeat_{0};
  core::Nanoseconds last_master_heartbeat_{0};
  bool consumer_armed_ = false;
  bool consumer_expired_ = false;
  core::Nanoseconds last_rpdo_{0};
  bool rpdo_armed_ = false;
  bool rpdo_expired_ = false;
  std::array<hal::CanFrame, 2> latched_rpdo_{};
  std::array<bool, 2> rpdo_pending_{};
  std::uint64_t sync_count_ = 0;
  std::uint64_t malformed_ = 0;
  double velocity_ = 0.0;         ///< actual [velocity unit]
  double ramp_velocity_ = 0.0;    ///< profile generator output [velocity unit]
  double position_ = 0.0;         ///< [counts]
  bool fault_condition_ = false;  ///< persistent (encoder) fault present
  std::atomic<std::uint32_t> pending_faults_{0};
  std::atomic<bool> clear_condition_{false};
  core::SeqLock<EmulatorSnapshot> published_;
};

}  // namespace amr::firmware_if::emulator
