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
#include "amr/hal/can_bus.hpp"

namespace amr::firmware_if::emulator {

/// The two wheel modules of one robot, emulated, each on a CAN port of its own: a port of an
/// in-process VirtualCanHub (VirtualWheelRig) or a SocketCAN socket on vcan (`amr sim
/// --world-only`, where amrd's real driver boots them from another process). Node ids, encoder
/// and velocity unit come from the robot's configuration, as a real module is flashed with them.
class WheelModulePair {
 public:
  /// `left` and `right` outlive the pair.
  WheelModulePair(hal::CanBus& left, hal::CanBus& right, const config::CanConfig& can,
                  const config::WheelsConfig& wheels, const core::Clock& clock);
  ~WheelModulePair();
  WheelModulePair(const WheelModulePair&) = delete;
  WheelModulePair& operator=(const WheelModulePair&) = delete;

  /// Powers the modules on and runs each on a thread of its own (each module is its own
  /// microcontroller), stepping every `period`. `rt_priority` > 0: SCHED_FIFO at that priority
  /// where permitted, so a loaded machine cannot delay what stands for separate hardware;
  /// refused() then says whether the system allowed it.
  void start(core::Nanoseconds period = std::chrono::milliseconds(1), int rt_priority = 0);
  /// "" when the requested priority was granted (or none was asked for); valid after start().
  std::string refused() const;
  /// Stops and joins the module threads (also done by the destructor).
  void stop();
  /// Lockstep alternative to start(): handle frames and advance both modules to `now`.
  void step(core::Nanoseconds now) noexcept;

  /// Thread-safe: module 0 (left) or 1 (right).
  EmulatorSnapshot snapshot(std::size_t index) const noexcept {
    return modules_[index]->snapshot();
  }
  WheelModuleEmulator& module(std::size_t index) noexcept { return *modules_[index]; }

 private:
  const core::Clock& clock_;
  std::array<std::unique_ptr<WheelModuleEmulator>, 2> modules_;
  std::atomic<bool> stop_{false};
  std::atomic<int> refused_{0};
  std::atomic<int> started_{0};
  std::array<std::thread, 2> threads_;
};

/// Encoder counts per second per module velocity unit ("rpm", "0.1rpm", "counts_per_s").
double counts_per_s_per_velocity_unit(const config::WheelsConfig& wheels) noexcept;

/// One line describing both modules for logs: "left 402=... target=.. v=0.0, right ...".
std::string describe(const WheelModulePair& pair);

}  // namespace amr::firmware_if::emulator
