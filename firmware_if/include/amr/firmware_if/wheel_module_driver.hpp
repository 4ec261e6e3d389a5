#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

#include "amr/config/can_config.hpp"
#include "amr/core/clock.hpp"
#include "amr/core/result.hpp"
#include "amr/firmware_if/canopen.hpp"
#include "amr/firmware_if/cia402.hpp"
#include "amr/hal/can_bus.hpp"

namespace amr::firmware_if {

inline constexpr std::size_t kMaxWheelModules = 8;

/// Settings of the master side. Built from config::CanConfig by from_config().
struct DriverConfig {
  std::array<std::uint8_t, kMaxWheelModules> nodes{1, 2};
  std::size_t node_count = 2;
  std::uint8_t master_node_id = 0x7F;  ///< our heartbeat COB-ID 0x700 + this
  std::uint16_t heartbeat_producer_ms = 100;
  std::uint16_t heartbeat_consumer_ms = 300;
  core::Nanoseconds boot_timeout = std::chrono::seconds(5);
  core::Nanoseconds sdo_timeout = std::chrono::milliseconds(100);
  int sdo_retries = 2;  ///< extra attempts after a timeout (not after an abort)
  std::uint32_t profile_acceleration = 2000;
  std::uint32_t profile_deceleration = 3000;
  std::int16_t abort_connection_option = 3;
  /// How long cycle() waits for the TPDOs after its SYNC.
  core::Nanoseconds tpdo_deadline = std::chrono::milliseconds(3);
  /// A module is lost after this many heartbeat periods without one (DESIGN.md: 3).
  int heartbeat_loss_periods = 3;

  static DriverConfig from_config(const config::CanConfig& c);
};

/// Why the driver stopped the wheels, per module.
enum class ModuleFault : std::uint8_t {
  none,
  heartbeat_lost,  ///< no heartbeat for heartbeat_loss_periods periods
  rebooted,        ///< boot-up message while operational (power glitch / reset)
  emcy,            ///< an EMCY with a non-zero error code; see last_emcy_code
  drive_fault,     ///< statusword reports fault without an EMCY seen
};
std::string_view to_string(ModuleFault f) noexcept;

/// What the driver knows about one module (updated by cycle()).
struct ModuleStatus {
  std::uint8_t node = 0;
  canopen::NmtState nmt = canopen::NmtState::boot_up;
  cia402::State state = cia402::State::not_ready_to_switch_on;
  std::uint16_t statusword = 0;
  std::uint16_t last_controlword = 0;
  std::int32_t position_counts = 0;     ///< 0x6064
  std::int32_t velocity = 0;            ///< 0x606C, module velocity unit
  std::int32_t commanded_velocity = 0;  ///< what the last RPDO carried
  bool lost = false;
  ModuleFault fault = ModuleFault::none;
  std::uint16_t last_emcy_code = 0;
  std::string_view last_fault_name = "none";  ///< static string: EMCY name or fault reason
  std::uint64_t tpdo_missed = 0;  ///< cycles in which a TPDO did not arrive by the deadline
  std::uint64_t emcy_count = 0;
  core::Nanoseconds last_heartbeat{0};
};

struct DriverStats {
  std::uint64_t cycles = 0;
  std::uint64_t tpdo_missed = 0;
  std::uint64_t malformed_frames = 0;  ///< wrong DLC / undecodable frames from our modules
  std::uint64_t foreign_frames = 0;    ///< frames of other nodes / unknown COB-IDs (ignored)
  std::uint64_t send_failures = 0;
  std::uint64_t sdo_aborts = 0;
  hal::CanBusStats bus{};
};

enum class CycleStatus {
  ok,          ///< all TPDOs arrived, all modules operation enabled (or enabling)
  degraded,    ///< some TPDOs missed the deadline this cycle
  stopped,     ///< the wheels are held stopped (fault, lost module or quick stop)
  bus_off,     ///< the bus is off / down: nothing was sent
  not_booted,  ///< boot() has not succeeded
};
std::string_view to_string(CycleStatus s) noexcept;

/// CiA 402 master for N wheel modules on one CAN bus (SYNC-driven, profile velocity mode).
///
/// Start-up (may block and allocate): boot() or, in lockstep simulation, poll_boot() until done.
/// Then once per control cycle: set_velocity() for each module and cycle(). The driver brings
/// every module to operation enabled (controlword 0x06, 0x07, 0x0F), watches heartbeats and
/// EMCYs, and holds all wheels stopped (quick stop, target 0, commands cleared) when any
/// module faults or is lost, until fault_reset().
///
/// cycle(), begin_cycle(), end_cycle(), set_velocity(), quick_stop() and fault_reset() are part
/// of the real-time control loop: they allocate nothing and take no lock (only CAN I/O waits,
/// bounded by tpdo_deadline). One thread owns the driver.
class WheelModuleDriver {
 public:
  WheelModuleDriver(hal::CanBus& bus, const core::Clock& clock, DriverConfig config);

  /// NMT reset communication -> SDO configuration -> NMT start, for all modules, blocking
  /// until done or failed. The error names the node, the step and what was expected.
  core::Status boot();

  enum class BootProgress { in_progress, done, failed };
  /// Non-blocking boot step for lockstep simulation: handles waiting frames and timers at
  /// `now`. After `failed`, boot_error() says why.
  BootProgress poll_boot(core::Nanoseconds now);
  const core::Error& boot_error() const noexcept { return boot_error_; }

  /// Commanded velocity for module `index` (0-based, configuration order) [velocity unit].
  void set_velocity(std::size_t index, std::int32_t velocity) noexcept;
  /// Holds every wheel stopped (quick stop) while `on`.
  void quick_stop(bool on) noexcept;
  /// Powers the drives off while `on` (clean shutdown): target velocity 0 and controlword
  /// "shutdown" (CiA 402 transition 8: operation enabled -> ready to switch on, power stage
  /// off), "disable voltage" from quick stop active. Off again: they are re-enabled as at boot.
  void set_disabled(bool on) noexcept;
  /// True when no module is operation enabled or quick stop active (the drives are off).
  bool all_disabled() const noexcept;
  /// Rising edge on controlword bit 7 for faulted modules; releases the stop once no module
  /// reports a fault. Lost modules need boot() again: returns false while one is lost.
  bool fault_reset() noexcept;

  /// One control cycle: begin_cycle() then end_cycle() waiting up to tpdo_deadline.
  CycleStatus cycle();
  /// Sends RPDOs, SYNC and (when due) our heartbeat; checks heartbeat timeouts.
  CycleStatus begin_cycle(core::Nanoseconds now) noexcept;
  /// Collects TPDOs / EMCYs / heartbeats until every module answered or `deadline` (absolute,
  /// clock time; pass `now` to poll without waiting, as a lockstep simulation does).
  CycleStatus end_cycle(core::Nanoseconds deadline) noexcept;

  std::size_t module_count() const noexcept { return config_.node_count; }
  const ModuleStatus& module(std::size_t index) const noexcept { return modules_[index]; }
  bool all_enabled() const noexcept;
  bool stopped() const noexcept { return stop_latched_ || quick_stop_; }
  bool booted() const noexcept { return booted_; }
  DriverStats stats() const noexcept;
  const DriverConfig& config() const noexcept { return config_; }

 private:
  struct SdoWrite {
    std::uint16_t index;
    std::uint8_t sub;
    std::uint32_t value;
    std::uint8_t size;
  };
  static constexpr std::size_t kMaxSdoWrites = 32;
  enum class BootStep : std::uint8_t {
    reset,
    wait_boot_up,
    sdo,
    wait_sdo,
    start,
    wait_operational,
    done
  };
  struct BootState {
    BootStep step = BootStep::reset;
    std::size_t sdo_index = 0;
    int attempts = 0;
    core::Nanoseconds deadline{0};
    bool boot_up_seen = false;
    bool sdo_answered = false;
    bool sdo_aborted = false;
    std::uint32_t abort_code = 0;
  };

  std::size_t build_sdo_plan(std::uint8_t node, std::span<SdoWrite> out) const noexcept;
  void handle_frame(const hal::CanFrame& f, core::Nanoseconds now) noexcept;
  int index_of(std::uint8_t node) const noexcept;
  std::uint16_t next_controlword(std::size_t i) const noexcept;
  void latch_stop() noexcept;
  bool send(const hal::CanFrame& f) noexcept;
  bool boot_module(std::size_t i, core::Nanoseconds now);

  hal::CanBus& bus_;
  const core::Clock& clock_;
  DriverConfig config_;
  std::array<ModuleStatus, kMaxWheelModules> modules_{};
  std::array<BootState, kMaxWheelModules> boot_{};
  std::array<std::array<SdoWrite, kMaxSdoWrites>, kMaxWheelModules> sdo_plan_{};
  std::array<std::size_t, kMaxWheelModules> sdo_plan_size_{};
  std::array<std::int32_t, kMaxWheelModules> command_{};
  std::array<std::uint8_t, kMaxWheelModules> received_{};  ///< bit 0 TPDO1, bit 1 TPDO2
  core::Error boot_error_{};
  bool boot_started_ = false;
  bool booted_ = false;
  bool stop_latched_ = false;
  bool quick_stop_ = false;
  bool disabled_ = false;
  bool reset_requested_ = false;
  core::Nanoseconds next_master_heartbeat_{0};
  DriverStats stats_{};
};

}  // namespace amr::firmware_if
