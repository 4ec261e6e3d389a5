#include "amr/sim/sim_robot.hpp"

#include <cmath>

namespace amr::sim {

void drive_body(DiscBody& body, const control::DiffDrive& kinematics,
                const config::WheelsConfig& wheels,
                const firmware_if::emulator::EmulatorSnapshot& left,
                const firmware_if::emulator::EmulatorSnapshot& right, double dt_s) noexcept {
  const double wl = kinematics.from_module_velocity(
      static_cast<std::int32_t>(std::lround(left.velocity)), wheels.left_inverted);
  const double wr = kinematics.from_module_velocity(
      static_cast<std::int32_t>(std::lround(right.velocity)), wheels.right_inverted);
  body.advance(wl * wheels.radius_m, wr * wheels.radius_m, wheels.track_width_m, dt_s);
}

SimRobotHardware::SimRobotHardware(const config::RobotConfig& config, const core::SimClock& clock,
                                   const core::Pose2& start, double radius_m, std::uint64_t seed)
    : lidar(LidarConfig{}, seed),
      kinematics_(config.wheels),
      wheels_(config.wheels),
      hub_(clock, 1 << 12) {
  body.pose = start;
  body.radius_m = radius_m;
  const firmware_if::DriverConfig dc = firmware_if::DriverConfig::from_config(config.can);
  master_port_ = hub_.connect("master", seed * 16 + 1);
  for (std::size_t i = 0; i < 2; ++i) {
    module_ports_[i] = hub_.connect("node" + std::to_string(dc.nodes[i]), seed * 16 + 2 + i);
    firmware_if::emulator::EmulatorConfig ec;
    ec.node_id = dc.nodes[i];
    ec.encoder_counts_per_rev = config.wheels.encoder_counts_per_rev;
    modules_[i] =
        std::make_unique<firmware_if::emulator::WheelModuleEmulator>(*module_ports_[i], ec);
    modules_[i]->power_on(clock.now());
  }
  driver_ = std::make_unique<firmware_if::WheelModuleDriver>(*master_port_, clock, dc);
}

void SimRobotHardware::step(core::Nanoseconds now, double dt_s) noexcept {
  for (auto& m : modules_) {
    m->step(now);
  }
  drive_body(body, kinematics_, wheels_, modules_[0]->snapshot(), modules_[1]->snapshot(), dt_s);
}

}  // namespace amr::sim
