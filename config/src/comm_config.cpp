#include "amr/config/comm_config.hpp"

#include "amr/config/yaml_reader.hpp"

namespace amr::config {

void read_section(MapReader& r, CommConfig& c, CommSide side) {
  r.field("domain_id", c.domain_id, in_range(kMinDomainId, kMaxDomainId))
      .field("transport", c.transport, one_of({"local", "network"}))
      .field("interfaces", c.interfaces)
      .field("discovery_server", c.discovery_server)
      .field("secure", c.secure)
      .field("keystore", c.keystore);
  {
    MapReader ros2 = r.section("ros2");
    read_section(ros2, c.ros2, side == CommSide::robot);
  }
  if (c.transport == "network" && c.interfaces.empty()) {
    r.report("interfaces", "expected at least one interface when transport is network");
  }
  if (c.secure && c.keystore.empty()) {
    r.report("keystore", "expected a keystore directory when secure is true");
  }
  r.finish();
}

CommConfig server_comm_defaults() {
  CommConfig c;
  c.ros2.ros_namespace.clear();
  return c;
}

}  // namespace amr::config
