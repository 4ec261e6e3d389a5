#pragma once

#include <array>
#include <atomic>
#include <memory>
#include <string>
#include <thread>

#include "amr/config/can_config.hpp"
#include "amr/config/wheels_config.hpp"
#include "amr/core/clock.hpp"
#include "amr/firmware_if/emulator/wheel_module_emulator.hpp"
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
  /// Powers the modules on and runs them on a thread of their own, stepping every `period`.
  void start(core::Nanoseconds period = std::chrono::milliseconds(1));
  /// Stops and joins the module thread (also done by the destructor).
  void stop();
  /// Lockstep alternative to start(): handle frames and advance both modules to `now`.
  void step(core::Nanoseconds now) noexcept;

  /// Thread-safe: module 0 (left) or 1 (right).
  EmulatorSnapshot snapshot(std::size_t index) const noexcept {
    return modules_[index]->snapshot();
  }
  WheelModuleEmulator& module(std::size_t index) noexcept { return *modules_[index]; }
  hal::VirtualCanHub& hub() noexcept { return hub_; }

 private:
  const core::Clock& clock_;
  hal::VirtualCanHub hub_;
  std::unique_ptr<hal::VirtualCanBus> master_port_;
  std::array<std::unique_ptr<hal::VirtualCanBus>, 2> module_ports_;
  std::array<std::unique_ptr<WheelModuleEmulator>, 2> modules_;
  std::atomic<bool> stop_{false};
  std::array<std::thread, 2> threads_;
};

/// Encoder counts per second per module velocity unit ("rpm", "0.1rpm", "counts_per_s").
double counts_per_s_per_velocity_unit(const config::WheelsConfig& wheels) noexcept;

/// One line describing both modules for logs: "left node 1: 402=... v=0.0, right node 2: ...".
std::string describe(const VirtualWheelRig& rig);

}  // namespace amr::firmware_if::emulator
