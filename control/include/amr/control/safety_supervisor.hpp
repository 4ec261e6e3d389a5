#pragma once

#include <cstdint>
#include <string_view>

namespace amr::control {

enum class SafetyState : std::uint8_t { booting, ready, driving, stopping, fault };

/// Why the robot is stopping or stopped. The newest cause is kept until recovery.
enum class StopReason : std::uint8_t {
  none,
  boot_failed,
  module_fault,   ///< a wheel module reported a fault (EMCY / statusword fault bit)
  module_lost,    ///< a module's heartbeat stopped
  bus_off,        ///< the CAN controller went bus-off
  tpdo_missing,   ///< a module's TPDO was missing for tpdo_miss_limit cycles
  stale_command,  ///< no velocity command for cmd_timeout
  estop,          ///< the explicit emergency stop input
};

std::string_view to_string(SafetyState state) noexcept;
std::string_view to_string(StopReason reason) noexcept;

/// What the supervisor sees in one control cycle.
struct SafetyInputs {
  bool drive_booted = false;  ///< every module reached operation enabled
  bool boot_failed = false;
  bool module_fault = false;
  bool module_lost = false;
  bool bus_off = false;
  int tpdo_missing_cycles = 0;  ///< worst module: consecutive cycles without its TPDO
  bool command_stale = false;   ///< newest command older than cmd_timeout
  bool command_nonzero = false;
  bool estop = false;
  bool stopped = false;  ///< measured wheel speeds are ~0
};

/// How the control loop must drive the wheels this cycle.
enum class DriveMode : std::uint8_t {
  disabled,      ///< not booted: send nothing but the boot sequence
  drive,         ///< apply the limited command
  ramp_to_zero,  ///< ramp the command to zero at the deceleration limits (stale command)
  zero_now,      ///< target velocity 0 on both modules this cycle (a module or bus fault)
  quick_stop,    ///< CiA 402 quick stop on both modules (e-stop)
};

/// The safety state machine of the control loop.
///
/// booting -> ready when the drive is booted; ready <-> driving with the command; any fault
/// input -> stopping (both wheels to zero within this cycle) -> fault once stopped; a stale
/// command -> stopping (ramp at the deceleration limit) -> ready once stopped; e-stop ->
/// quick stop -> fault. Leaving fault needs request_recovery() AND every fault input clear:
/// never automatic while a fault is present.
///
/// Part of the real-time loop: update() is pure logic (no allocation, no lock).
class SafetySupervisor {
 public:
  explicit SafetySupervisor(int tpdo_miss_limit) : tpdo_miss_limit_(tpdo_miss_limit) {}

  DriveMode update(const SafetyInputs& in) noexcept;
  /// Asks to leave the fault state; honoured at the next update() whose inputs are clear.
  void request_recovery() noexcept { recovery_requested_ = true; }

  SafetyState state() const noexcept { return state_; }
  StopReason reason() const noexcept { return reason_; }

 private:
  StopReason fault_in(const SafetyInputs& in) const noexcept;

  int tpdo_miss_limit_;
  SafetyState state_ = SafetyState::booting;
  StopReason reason_ = StopReason::none;
  bool recovery_requested_ = false;
};

}  // namespace amr::control
