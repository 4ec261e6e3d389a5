#include "amr/control/safety_supervisor.hpp"

namespace amr::control {

std::string_view to_string(SafetyState state) noexcept {
  switch (state) {
    case SafetyState::booting:
      return "booting";
    case SafetyState::ready:
      return "ready";
    case SafetyState::driving:
      return "driving";
    case SafetyState::stopping:
      return "stopping";
    case SafetyState::fault:
      return "fault";
  }
  return "unknown";
}

std::string_view to_string(StopReason reason) noexcept {
  switch (reason) {
    case StopReason::none:
      return "none";
    case StopReason::boot_failed:
      return "boot failed";
    case StopReason::module_fault:
      return "module fault";
    case StopReason::module_lost:
      return "module lost";
    case StopReason::bus_off:
      return "bus off";
    case StopReason::tpdo_missing:
      return "TPDO missing";
    case StopReason::stale_command:
      return "stale command";
    case StopReason::estop:
      return "emergency stop";
  }
  return "unknown";
}

StopReason SafetySupervisor::fault_in(const SafetyInputs& in) const noexcept {
  // Ordered by severity: the first that applies names the stop.
  if (in.estop) {
    return StopReason::estop;
  }
  if (in.bus_off) {
    return StopReason::bus_off;
  }
  if (in.module_lost) {
    return StopReason::module_lost;
  }
  if (in.module_fault) {
    return StopReason::module_fault;
  }
  if (in.tpdo_missing_cycles >= tpdo_miss_limit_) {
    return StopReason::tpdo_missing;
  }
  if (in.boot_failed) {
    return StopReason::boot_failed;
  }
  return StopReason::none;
}

DriveMode SafetySupervisor::update(const SafetyInputs& in) noexcept {
  const StopReason fault = fault_in(in);
  const bool recovery = recovery_requested_;
  recovery_requested_ = false;

  if (fault == StopReason::estop) {
    if (state_ != SafetyState::fault) {
      state_ = in.stopped ? SafetyState::fault : SafetyState::stopping;
    }
    reason_ = StopReason::estop;
    return DriveMode::quick_stop;
  }
  if (fault != StopReason::none && state_ != SafetyState::fault) {
    // A fault during boot leaves nothing to stop; otherwise stop first, then latch.
    const bool was_booting = state_ == SafetyState::booting;
    state_ = (in.stopped || was_booting) ? SafetyState::fault : SafetyState::stopping;
    reason_ = fault;
    return was_booting ? DriveMode::disabled : DriveMode::zero_now;
  }

  switch (state_) {
    case SafetyState::booting:
      if (in.drive_booted) {
        state_ = SafetyState::ready;
        return DriveMode::drive;
      }
      return DriveMode::disabled;
    case SafetyState::fault:
      if (recovery && fault == StopReason::none) {
        state_ = in.drive_booted ? SafetyState::ready : SafetyState::booting;
        reason_ = StopReason::none;
        return in.drive_booted ? DriveMode::drive : DriveMode::disabled;
      }
      return reason_ == StopReason::estop ? DriveMode::quick_stop : DriveMode::zero_now;
    case SafetyState::stopping:
      if (reason_ == StopReason::stale_command) {
        if (!in.command_stale) {
          state_ = SafetyState::driving;  // a fresh command: a stale stop is not a fault
          reason_ = StopReason::none;
          return DriveMode::drive;
        }
        if (in.stopped) {
          state_ = SafetyState::ready;
        }
        return DriveMode::ramp_to_zero;
      }
      if (in.stopped) {
        state_ = SafetyState::fault;  // a fault stop latches once the robot is at rest
      }
      return reason_ == StopReason::estop ? DriveMode::quick_stop : DriveMode::zero_now;
    case SafetyState::ready:
    case SafetyState::driving:
      if (in.command_stale) {
        if (state_ == SafetyState::driving && !in.stopped) {
          state_ = SafetyState::stopping;
          reason_ = StopReason::stale_command;
        }
        return DriveMode::ramp_to_zero;
      }
      state_ = in.command_nonzero || !in.stopped ? SafetyState::driving : SafetyState::ready;
      reason_ = StopReason::none;
      return DriveMode::drive;
  }
  return DriveMode::zero_now;
}

}  // namespace amr::control
