#include "amr/control/drive_controller.hpp"

#include <cmath>

namespace amr::control {

namespace {

constexpr std::size_t kLeft = 0;
constexpr std::size_t kRight = 1;
constexpr double kStoppedWheelRadS = 0.05;  // below this both wheels count as stopped
constexpr int kRecoveryWindowCycles = 50;

bool module_faulted(const firmware_if::ModuleStatus& m) noexcept {
  return m.fault == firmware_if::ModuleFault::emcy ||
         m.fault == firmware_if::ModuleFault::drive_fault ||
         m.fault == firmware_if::ModuleFault::rebooted;
}

}  // namespace

DriveController::DriveController(firmware_if::WheelModuleDriver& driver,
                                 const config::WheelsConfig& wheels,
                                 const config::ControlConfig& control)
    : driver_(driver),
      drive_(wheels),
      control_(control),
      odometry_(drive_),
      limiter_(control),
      supervisor_(control.tpdo_miss_limit) {}

void DriveController::cycle(core::Nanoseconds now) noexcept {
  begin(now);
  end(now + driver_.config().tpdo_deadline);
}

void DriveController::begin(core::Nanoseconds now) noexcept {
  cycle_start_ = now;
  begin_status_ = driver_.begin_cycle(now);
}

void DriveController::end(core::Nanoseconds deadline) noexcept {
  firmware_if::CycleStatus status = begin_status_;
  if (status != firmware_if::CycleStatus::bus_off &&
      status != firmware_if::CycleStatus::not_booted) {
    const auto collected = driver_.end_cycle(deadline);
    status = status == firmware_if::CycleStatus::stopped ? status : collected;
  }
  apply(cycle_start_, status);
}

void DriveController::apply(core::Nanoseconds now, firmware_if::CycleStatus status) noexcept {
  ++cycles_;
  const double dt = last_cycle_.count() > 0 ? core::to_seconds(now - last_cycle_) : 0.0;
  last_cycle_ = now;

  const auto& left = driver_.module(kLeft);
  const auto& right = driver_.module(kRight);
  const bool booted = driver_.booted();
  if (booted && status != firmware_if::CycleStatus::bus_off) {
    if (!odometry_started_) {
      odometry_.reset({}, left.position_counts, right.position_counts);
      odometry_started_ = true;
      last_odometry_ = now;
    } else if (status != firmware_if::CycleStatus::degraded) {
      // Not on a cycle that missed a TPDO: that module's position is stale, so its wheel
      // would read 0 now and the whole gap next cycle over one period (with 5 % CAN frame
      // loss, 0.75 m/s for 0.3, and a false turn). The next complete cycle integrates the
      // gap over the time it spans.
      odometry_.update(left.position_counts, right.position_counts,
                       core::to_seconds(now - last_odometry_));
      last_odometry_ = now;
    }
  }
  tpdo_missing_cycles_ =
      status == firmware_if::CycleStatus::degraded ? tpdo_missing_cycles_ + 1 : 0;

  const VelocityCommand cmd = command_.read();
  const bool stale = core::to_seconds(now - cmd.stamp) > control_.cmd_timeout_s;
  const auto& wheels = drive_.config();
  const double left_speed =
      std::abs(drive_.from_module_velocity(left.velocity, wheels.left_inverted));
  const double right_speed =
      std::abs(drive_.from_module_velocity(right.velocity, wheels.right_inverted));

  SafetyInputs in;
  in.drive_booted = booted && driver_.all_enabled();
  in.module_fault = module_faulted(left) || module_faulted(right);
  in.module_lost = left.lost || right.lost;
  in.bus_off = status == firmware_if::CycleStatus::bus_off;
  in.tpdo_missing_cycles = tpdo_missing_cycles_;
  in.command_stale = stale;
  in.command_nonzero = !stale && (cmd.twist.v != 0.0 || cmd.twist.w != 0.0);
  in.estop = estop_.load(std::memory_order_acquire);
  in.stopped = left_speed < kStoppedWheelRadS && right_speed < kStoppedWheelRadS;
  if (recovery_.exchange(false, std::memory_order_acq_rel)) {
    (void)driver_.fault_reset();  // the rising edge of controlword bit 7
    recovery_cycles_left_ = kRecoveryWindowCycles;
  }
  if (in.estop) {
    // A recovery asked for while the e-stop is held is refused, not deferred: releasing the
    // e-stop must never restart the robot by itself (found by the HIL control test).
    recovery_cycles_left_ = 0;
  }
  if (recovery_cycles_left_ > 0) {
    // The modules need a few cycles to leave their fault state; the request stays pending
    // that long, and lapses if a fault persists (recovery is never automatic).
    --recovery_cycles_left_;
    supervisor_.request_recovery();
  }
  const DriveMode mode = supervisor_.update(in);
  if (supervisor_.state() != SafetyState::fault) {
    recovery_cycles_left_ = 0;
  }

  core::Twist2 twist{};
  switch (mode) {
    case DriveMode::drive:
      driver_.quick_stop(false);
      twist = dt > 0.0 ? limiter_.step(cmd.twist, dt) : limiter_.current();
      break;
    case DriveMode::ramp_to_zero:
      driver_.quick_stop(false);
      twist = dt > 0.0 ? limiter_.stop_step(dt) : limiter_.current();
      break;
    case DriveMode::quick_stop:
      driver_.quick_stop(true);
      limiter_.reset();
      break;
    case DriveMode::disabled:
      // Booting (also right after a recovery): the modules must be enabled again, which a
      // quick stop left over from an e-stop would block forever. Targets stay zero.
      driver_.quick_stop(false);
      limiter_.reset();
      break;
    case DriveMode::zero_now:
      limiter_.reset();
      break;
  }
  const WheelSpeeds speeds = drive_.saturate(drive_.to_wheels(twist));
  driver_.set_velocity(kLeft, drive_.to_module_velocity(speeds.left_rad_s, wheels.left_inverted));
  driver_.set_velocity(kRight,
                       drive_.to_module_velocity(speeds.right_rad_s, wheels.right_inverted));

  ControlOutputs out;
  out.odometry = odometry_.state();
  out.commanded = drive_.to_body(speeds);
  out.state = supervisor_.state();
  out.reason = supervisor_.reason();
  out.mode = mode;
  out.bus = status;
  out.tpdo_missing_cycles = tpdo_missing_cycles_;
  out.cycles = cycles_;
  out.stamp = now;
  outputs_.write(out);
}

}  // namespace amr::control
