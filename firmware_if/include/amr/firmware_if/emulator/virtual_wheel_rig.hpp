#pragma once

#include <array>
#include <memory>
#include <string>

#include "amr/config/can_config.hpp"
#include "amr/config/wheels_config.hpp"
#include "amr/core/clock.hpp"
#include "amr/firmware_if/emulator/wheel_module_pair.hpp"
#include "amr/hal/virtual_can_bus.hpp"

namespace amr::firmware_if::emulator {

/// The two wheel modules of one robot, emulated, on an in-process CAN bus: a VirtualCanHub,
/// the master's port (hand it to the real WheelModuleDriver) and one WheelModuleEmulator per
/// module with the node ids, encoder and velocity unit of the robot's configuration.
///
/// This is hardware, faked honestly: the driver boots the modules over CANopen (NMT, SDO,
/// heartbeats), the modules follow CiA 402 and their motor model, and nothing is short-cut.
/// `amrd --can virtual` and tests run it in real time (start()); a lockstep simulation calls
/// step() from its scheduler instead.
class VirtualWheelRig {
 public:
  VirtualWheelRig(const config::CanConfig& can, const config::WheelsConfig& wheels,
                  const core::Clock& clock);
  ~VirtualWheelRig();
  VirtualWheelRig(const VirtualWheelRig&) = delete;
  VirtualWheelRig& operator=(const VirtualWheelRig&) = delete;

  /// The master's port on the bus (for WheelModuleDriver).
  hal::CanBus& master_port() noexcept { return *master_port_; }
  /// Powers the modules on and runs them on threads of their own, stepping every `period`.
  void start(core::Nanoseconds period = std::chrono::milliseconds(1)) { modules_->start(period); }
  /// Stops and joins the module threads (also done by the destructor).
  void stop() { modules_->stop(); }
  /// Lockstep alternative to start(): handle frames and advance both modules to `now`.
  void step(core::Nanoseconds now) noexcept { modules_->step(now); }

  /// Thread-safe: module 0 (left) or 1 (right).
  EmulatorSnapshot snapshot(std::size_t index) const noexcept { return modules_->snapshot(index); }
  WheelModuleEmulator& module(std::size_t index) noexcept { return modules_->module(index); }
  const WheelModulePair& modules() const noexcept { return *modules_; }
  hal::VirtualCanHub& hub() noexcept { return hub_; }

 private:
  hal::VirtualCanHub hub_;
  std::unique_ptr<hal::VirtualCanBus> master_port_;
  std::array<std::unique_ptr<hal::VirtualCanBus>, 2> module_ports_;
  std::unique_ptr<WheelModulePair> modules_;  // after the ports: stopped before they go
};

/// One line describing both modules for logs: "left 402=... target=.. v=0.0, right ...".
inline std::string describe(const VirtualWheelRig& rig) {
  return describe(rig.modules());
}

}  // namespace amr::firmware_if::emulator
