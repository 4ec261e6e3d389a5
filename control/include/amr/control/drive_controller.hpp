#pragma once

#include <atomic>
#include <cstdint>

#include "amr/config/control_config.hpp"
#include "amr/config/wheels_config.hpp"
#include "amr/control/diff_drive.hpp"
#include "amr/control/odometry.hpp"
#include "amr/control/safety_supervisor.hpp"
#include "amr/control/twist_limiter.hpp"
#include "amr/core/clock.hpp"
#include "amr/core/seqlock.hpp"
#include "amr/firmware_if/wheel_module_driver.hpp"

namespace amr::control {

/// A velocity command as the planner writes it.
struct VelocityCommand {
  core::Twist2 twist{};
  core::Nanoseconds stamp{0};  ///< when it was issued (control clock)
};

/// What the control loop publishes every cycle.
struct ControlOutputs {
  OdometryState odometry{};
  core::Twist2 commanded{};  ///< the limited twist sent to the wheels this cycle
  SafetyState state = SafetyState::booting;
  StopReason reason = StopReason::none;
  DriveMode mode = DriveMode::disabled;
  firmware_if::CycleStatus bus = firmware_if::CycleStatus::not_booted;
  int tpdo_missing_cycles = 0;
  std::uint64_t cycles = 0;
  core::Nanoseconds stamp{0};  ///< cycle start
};

/// The body of the robot's control loop: one SYNC round with both wheel modules, odometry,
/// the newest velocity command within limits, and the safety supervisor.
///
/// Module 0 of the driver is the left wheel, module 1 the right. Inputs (command, e-stop,
/// recovery) and outputs cross threads through single-writer lock-free buffers, so the planner
/// and the rest of the robot never block the loop and the loop never blocks them.
///
/// This is part of the real-time update loop: cycle(), begin() and end() allocate nothing,
/// take no lock and do no I/O but CAN (test_control_loop_no_alloc counts allocations).
class DriveController {
 public:
  DriveController(firmware_if::WheelModuleDriver& driver, const config::WheelsConfig& wheels,
                  const config::ControlConfig& control);

  // ---- inputs, any thread -------------------------------------------------------------
  /// Single writer (the planner). A command older than cmd_timeout ramps to zero.
  void command(const VelocityCommand& cmd) noexcept { command_.write(cmd); }
  void set_estop(bool on) noexcept { estop_.store(on, std::memory_order_release); }
  /// Leaves the fault state once every fault input is clear (never automatic). The request
  /// stays pending a few cycles while the modules reset; one made while the e-stop is held is
  /// refused, so releasing the e-stop never restarts the robot by itself.
  void request_recovery() noexcept { recovery_.store(true, std::memory_order_release); }

  // ---- outputs, any thread ------------------------------------------------------------
  ControlOutputs outputs() const noexcept { return outputs_.read(); }

  // ---- the loop body, control thread only ---------------------------------------------
  /// Threaded mode: begin(now), wait for the TPDOs up to the driver's deadline, end().
  void cycle(core::Nanoseconds now) noexcept;
  /// Lockstep mode, first half: sends the RPDOs computed last cycle, SYNC and heartbeat.
  void begin(core::Nanoseconds now) noexcept;
  /// Lockstep mode, second half: collects TPDOs until `deadline` (pass now to poll), then runs
  /// odometry, supervisor and limits and stages the next RPDOs.
  void end(core::Nanoseconds deadline) noexcept;

 private:
  void apply(core::Nanoseconds now, firmware_if::CycleStatus status) noexcept;

  firmware_if::WheelModuleDriver& driver_;
  DiffDrive drive_;
  config::ControlConfig control_;
  Odometry odometry_;
  TwistLimiter limiter_;
  SafetySupervisor supervisor_;
  core::SeqLock<VelocityCommand> command_{};
  core::SeqLock<ControlOutputs> outputs_{};
  std::atomic<bool> estop_{false};
  std::atomic<bool> recovery_{false};
  firmware_if::CycleStatus begin_status_ = firmware_if::CycleStatus::not_booted;
  core::Nanoseconds cycle_start_{0};
  core::Nanoseconds last_cycle_{0};
  core::Nanoseconds last_odometry_{0};  ///< the last cycle whose positions were integrated
  int tpdo_missing_cycles_ = 0;
  int recovery_cycles_left_ = 0;  // a recovery request stays pending while modules reset
  std::uint64_t cycles_ = 0;
  bool odometry_started_ = false;
};

}  // namespace amr::control
