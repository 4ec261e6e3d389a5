#pragma once

#include <array>
#include <memory>

#include "amr/config/robot_config.hpp"
#include "amr/control/diff_drive.hpp"
#include "amr/core/clock.hpp"
#include "amr/firmware_if/emulator/wheel_module_emulator.hpp"
#include "amr/firmware_if/wheel_module_driver.hpp"
#include "amr/hal/virtual_can_bus.hpp"
#include "amr/sim/disc_body.hpp"
#include "amr/sim/lidar.hpp"

namespace amr::sim {

/// Moves `body` by dt_s at the wheel speeds the two modules actually produce (their motor
/// model, acceleration limits and faults included), converted as the robot's wheels are.
void drive_body(DiscBody& body, const control::DiffDrive& kinematics,
                const config::WheelsConfig& wheels,
                const firmware_if::emulator::EmulatorSnapshot& left,
                const firmware_if::emulator::EmulatorSnapshot& right, double dt_s) noexcept;

/// One simulated robot's hardware: its own CAN bus (VirtualCanBus) with the master port the
/// real driver uses and two emulated wheel modules (the module firmware, simulated), a disc
/// body that moves with the wheel speeds the modules really produce, and a lidar.
class SimRobotHardware {
 public:
  SimRobotHardware(const config::RobotConfig& config, const core::SimClock& clock,
                   const core::Pose2& start, double radius_m, std::uint64_t seed);

  firmware_if::WheelModuleDriver& driver() noexcept { return *driver_; }
  /// Emulators handle their frames and advance; the body moves by dt_s at the modules'
  /// actual wheel speeds.
  void step(core::Nanoseconds now, double dt_s) noexcept;
  firmware_if::emulator::WheelModuleEmulator& module(std::size_t i) noexcept {
    return *modules_[i];
  }

  DiscBody body;
  SimLidar lidar;

 private:
  control::DiffDrive kinematics_;
  config::WheelsConfig wheels_;
  hal::VirtualCanHub hub_;
  std::unique_ptr<hal::VirtualCanBus> master_port_;
  std::array<std::unique_ptr<hal::VirtualCanBus>, 2> module_ports_;
  std::array<std::unique_ptr<firmware_if::emulator::WheelModuleEmulator>, 2> modules_;
  std::unique_ptr<firmware_if::WheelModuleDriver> driver_;
};

}  // namespace amr::sim
