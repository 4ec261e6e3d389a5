#include "amr/config/can_config.hpp"

#include "amr/config/yaml_reader.hpp"

namespace amr::config {

void read_section(MapReader& r, CanConfig& c) {
  r.field("interface", c.interface)
      .field("bitrate_bps", c.bitrate_bps, in_range(10'000, 1'000'000))
      .field("left_node_id", c.left_node_id, in_range(1, 127))
      .field("right_node_id", c.right_node_id, in_range(1, 127))
      .field("heartbeat_producer_ms", c.heartbeat_producer_ms, in_range(10, 10'000))
      .field("heartbeat_consumer_ms", c.heartbeat_consumer_ms, in_range(10, 30'000))
      .field("boot_timeout_s", c.boot_timeout_s, greater_than(0.0))
      .field("sdo_timeout_s", c.sdo_timeout_s, greater_than(0.0))
      .field("profile_acceleration", c.profile_acceleration, greater_than(0))
      .field("profile_deceleration", c.profile_deceleration, greater_than(0))
      .field("abort_connection_option", c.abort_connection_option, in_range(0, 3));
  if (c.interface.empty()) {
    r.report("interface", "expected a SocketCAN interface name, got an empty string");
  }
  if (c.left_node_id == c.right_node_id) {
    r.report("right_node_id", "expected a node id different from left_node_id (" +
                                  std::to_string(c.left_node_id) + ")");
  }
  if (c.heartbeat_consumer_ms <= c.heartbeat_producer_ms) {
    r.report("heartbeat_consumer_ms", "expected more than heartbeat_producer_ms (" +
                                          std::to_string(c.heartbeat_producer_ms) + "), got " +
                                          std::to_string(c.heartbeat_consumer_ms));
  }
  r.finish();
}

}  // namespace amr::config
