#pragma once

#include <cstdint>
#include <string>

namespace amr::config {

class MapReader;

/// The CAN bus and the two wheel modules on it (CiA 301 / 402). See DESIGN.md, wheel-module
/// protocol.
struct CanConfig {
  std::string interface = "can0";             ///< SocketCAN interface name
  std::uint32_t bitrate_bps = 500'000;        ///< documented for `ip link`; the kernel sets it
  std::uint8_t left_node_id = 1;              ///< CANopen node id, 1..127
  std::uint8_t right_node_id = 2;             ///< CANopen node id, 1..127
  std::uint16_t heartbeat_producer_ms = 100;  ///< 0x1017 written to each module
  std::uint16_t heartbeat_consumer_ms = 300;  ///< 0x1016: module stops if the master is silent
  double boot_timeout_s = 5.0;                ///< per boot step
  double sdo_timeout_s = 0.1;                 ///< per expedited SDO transfer
  std::uint32_t profile_acceleration = 2000;  ///< 0x6083, in the module's velocity unit per s
  std::uint32_t profile_deceleration = 3000;  ///< 0x6084, same unit
  /// 0x6007 abort connection option: 0 none, 1 fault, 2 disable voltage, 3 quick stop.
  std::int16_t abort_connection_option = 3;
  bool operator==(const CanConfig&) const = default;
};

void read_section(MapReader& reader, CanConfig& config);

}  // namespace amr::config
