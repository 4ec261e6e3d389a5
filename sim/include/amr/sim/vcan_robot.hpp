#pragma once

#include <memory>
#include <string>

#include "amr/config/robot_config.hpp"
#include "amr/control/diff_drive.hpp"
#include "amr/core/clock.hpp"
#include "amr/core/result.hpp"
#include "amr/core/seqlock.hpp"
#include "amr/firmware_if/emulator/wheel_module_pair.hpp"
#include "amr/hal/socket_can_bus.hpp"
#include "amr/sim/disc_body.hpp"

namespace amr::sim {

/// Where a body is, for the threads that read it.
struct BodyState {
  core::Pose2 pose{};
  core::Twist2 velocity{};
};

/// One robot's body in a multi-process run (`amr sim --world-only`): its two wheel modules
/// emulated on the robot's SocketCAN interface, each on a socket of its own as each module is
/// a node of its own, where amrd's real driver boots and commands them from its process; and a
/// disc that moves at the wheel speeds the modules produce.
class VcanRobotBody {
 public:
  /// Opens two sockets on `interface`. Errors name the interface (not_supported: this kernel
  /// has no AF_CAN; run under scripts/hil-vm).
  static core::Result<std::unique_ptr<VcanRobotBody>> open(const config::RobotConfig& config,
                                                           const std::string& interface,
                                                           const core::Pose2& start,
                                                           double radius_m,
                                                           const core::Clock& clock);
  ~VcanRobotBody();
  VcanRobotBody(const VcanRobotBody&) = delete;
  VcanRobotBody& operator=(const VcanRobotBody&) = delete;

  /// Powers the modules on (they answer the master from now on, each on a thread of its own,
  /// SCHED_FIFO `rt_priority` where permitted). A 2 ms firmware step: frames are answered as
  /// they come in whatever the step.
  void start_modules(int rt_priority) {
    modules_->start(std::chrono::milliseconds(2), rt_priority);
  }

  /// The physics thread only: moves the disc by dt_s at the modules' current wheel speeds.
  void advance(double dt_s) noexcept;
  /// Any thread.
  BodyState state() const noexcept { return state_.read(); }
  double radius_m() const noexcept { return body_.radius_m; }
  const firmware_if::emulator::WheelModulePair& modules() const noexcept { return *modules_; }

 private:
  VcanRobotBody(const config::RobotConfig& config, const core::Pose2& start, double radius_m);

  config::WheelsConfig wheels_;
  control::DiffDrive kinematics_;
  DiscBody body_;
  core::SeqLock<BodyState> state_;
  std::unique_ptr<hal::SocketCanBus> left_bus_;
  std::unique_ptr<hal::SocketCanBus> right_bus_;
  std::unique_ptr<firmware_if::emulator::WheelModulePair> modules_;  // stopped before the buses
};

}  // namespace amr::sim
