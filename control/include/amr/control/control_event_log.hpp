#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string_view>

#include "amr/control/drive_controller.hpp"
#include "amr/firmware_if/wheel_module_driver.hpp"

namespace amr::control {

/// One change seen by the control thread: the supervisor's state / reason / drive mode, or a
/// wheel module's view in the driver (lost, fault, CiA 402 state).
struct ControlEvent {
  enum class Kind : std::uint8_t { supervisor, module };
  Kind kind = Kind::supervisor;
  core::Nanoseconds stamp{0};  ///< start of the cycle that produced the change
  std::uint64_t cycle = 0;
  // Kind::supervisor
  SafetyState from = SafetyState::booting;
  SafetyState to = SafetyState::booting;
  StopReason reason = StopReason::none;
  DriveMode mode = DriveMode::disabled;
  double x_m = 0.0;    ///< odometry x at the change
  double v_m_s = 0.0;  ///< odometry velocity at the change
  // Kind::module
  std::uint8_t node = 0;
  bool lost = false;
  firmware_if::ModuleFault fault = firmware_if::ModuleFault::none;
  std::string_view fault_name = "none";  ///< static string (the driver's)
  firmware_if::cia402::State state = firmware_if::cia402::State::not_ready_to_switch_on;
  std::int32_t velocity = 0;  ///< module velocity unit, last TPDO2
};

/// Records what changed in the control loop, cycle by cycle, for another thread to print or
/// publish: the control thread calls observe() after each cycle; one reader drains with pop().
///
/// A fixed single-producer / single-consumer ring (release / acquire indices). When the reader
/// falls behind by kCapacity events, new events are dropped and counted (dropped()), never
/// waited for. This is part of the real-time update loop: observe() allocates nothing and takes
/// no lock (test_control_event_log counts allocations).
class ControlEventLog {
 public:
  static constexpr std::size_t kCapacity = 256;

  /// Control thread only: compares with the previous cycle and records every change.
  void observe(const ControlOutputs& out, const firmware_if::WheelModuleDriver& driver) noexcept;
  /// Reader thread only: the oldest unread event, false when none.
  bool pop(ControlEvent& event) noexcept;
  std::uint64_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }

 private:
  struct ModuleView {
    bool lost = false;
    firmware_if::ModuleFault fault = firmware_if::ModuleFault::none;
    firmware_if::cia402::State state = firmware_if::cia402::State::not_ready_to_switch_on;
  };
  void push(const ControlEvent& event) noexcept;

  std::array<ControlEvent, kCapacity> ring_{};
  std::atomic<std::uint64_t> head_{0};  // next write (producer)
  std::atomic<std::uint64_t> tail_{0};  // next read (consumer)
  std::atomic<std::uint64_t> dropped_{0};
  // Producer-side memory of the previous cycle.
  bool first_ = true;
  SafetyState state_ = SafetyState::booting;
  StopReason reason_ = StopReason::none;
  DriveMode mode_ = DriveMode::disabled;
  std::array<ModuleView, firmware_if::kMaxWheelModules> modules_{};
};

std::string_view to_string(DriveMode mode) noexcept;

}  // namespace amr::control
