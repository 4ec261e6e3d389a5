#pragma once
// A RobotNode's surroundings for unit tests that drive it by hand (plan_cycle, on_scan): an
// emulated wheel-module rig, an in-process bus with a server port, the inbox and a room map.
#include <memory>

#include "amr/comm/inprocess_bus.hpp"
#include "amr/firmware_if/emulator/virtual_wheel_rig.hpp"
#include "amr/robot/robot_node.hpp"
#include "room_map.hpp"

namespace amr::robot::testing {

struct NodeRig {
  core::SteadyClock clock;
  config::RobotConfig config;
  firmware_if::emulator::VirtualWheelRig wheels{config.can, config.wheels, clock};
  std::unique_ptr<firmware_if::WheelModuleDriver> driver;
  comm::InProcessBus bus;
  std::unique_ptr<comm::ServerPort> server;
  std::unique_ptr<comm::RobotPort> port;
  RobotInbox inbox;
  comm::Grid8Sample map = room();

  NodeRig() {
    driver = std::make_unique<firmware_if::WheelModuleDriver>(
        wheels.master_port(), clock, firmware_if::DriverConfig::from_config(config.can));
    auto made_server = bus.make_server_port();
    server = std::move(*made_server);
    (void)server->start({});
    auto made_port = bus.make_robot_port("amr_a");
    port = std::move(*made_port);
    (void)port->start(inbox.handlers());
  }
  RobotNodeOptions options() const {
    RobotNodeOptions o;
    o.robot_id = "amr_a";
    o.initial_pose = {1.0, 2.0, 0.0};
    o.layers = {"static", "inflation", "fleet"};
    o.config = config;
    o.config.amcl.max_particles = 300;
    o.config.amcl.min_particles = 100;
    return o;
  }
};

}  // namespace amr::robot::testing
