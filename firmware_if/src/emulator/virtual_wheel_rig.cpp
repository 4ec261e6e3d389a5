#include "amr/firmware_if/emulator/virtual_wheel_rig.hpp"

namespace amr::firmware_if::emulator {

VirtualWheelRig::VirtualWheelRig(const config::CanConfig& can, const config::WheelsConfig& wheels,
                                 const core::Clock& clock)
    : hub_(clock, 1 << 12) {
  master_port_ = hub_.connect("master", 1);
  const std::array<std::uint8_t, 2> nodes{can.left_node_id, can.right_node_id};
  for (std::size_t i = 0; i < 2; ++i) {
    module_ports_[i] = hub_.connect("node" + std::to_string(nodes[i]), 2 + i);
  }
  modules_ =
      std::make_unique<WheelModulePair>(*module_ports_[0], *module_ports_[1], can, wheels, clock);
}

VirtualWheelRig::~VirtualWheelRig() {
  stop();
}

}  // namespace amr::firmware_if::emulator
