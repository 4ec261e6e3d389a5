#include "amr/sim/vcan_robot.hpp"

#include "amr/sim/sim_robot.hpp"

namespace amr::sim {

VcanRobotBody::VcanRobotBody(const config::RobotConfig& config, const core::Pose2& start,
                             double radius_m)
    : wheels_(config.wheels), kinematics_(config.wheels) {
  body_.pose = start;
  body_.radius_m = radius_m;
  state_.write({body_.pose, body_.velocity});
}

VcanRobotBody::~VcanRobotBody() {
  if (modules_) {
    modules_->stop();
  }
}

core::Result<std::unique_ptr<VcanRobotBody>> VcanRobotBody::open(const config::RobotConfig& config,
                                                                 const std::string& interface,
                                                                 const core::Pose2& start,
                                                                 double radius_m,
                                                                 const core::Clock& clock) {
  auto body = std::unique_ptr<VcanRobotBody>(new VcanRobotBody(config, start, radius_m));
  for (auto* bus : {&body->left_bus_, &body->right_bus_}) {
    auto opened = hal::SocketCanBus::open(interface);
    if (!opened) {
      return core::make_error(opened.error().code,
                              "wheel modules on " + interface + ": " + opened.error().message);
    }
    *bus = std::move(*opened);
  }
  body->modules_ = std::make_unique<firmware_if::emulator::WheelModulePair>(
      *body->left_bus_, *body->right_bus_, config.can, config.wheels, clock);
  return body;
}

void VcanRobotBody::advance(double dt_s) noexcept {
  drive_body(body_, kinematics_, wheels_, modules_->snapshot(0), modules_->snapshot(1), dt_s);
  state_.write({body_.pose, body_.velocity});
}

}  // namespace amr::sim
