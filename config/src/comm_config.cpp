#include "amr/config/comm_config.hpp"

#include "amr/config/yaml_reader.hpp"

namespace amr::config {

void read_section(MapReader& r, CommConfig& c) {
  r.field("domain_id", c.domain_id, in_range(kMinDomainId, kMaxDomainId))
      .field("transport", c.transport, one_of({"local", "network"}))
      .field("interfaces", c.interfaces)
      .field("discovery_server", c.discovery_server)
      .field("secure", c.secure)
      .field("keystore", c.keystore);
  if (c.transport == "network" && c.interfaces.empty()) {
    r.report("interfaces", "expected at least one interface when transport is network");
  }
  if (c.secure && c.keystore.empty()) {
    r.report("keystore", "expected a keystore directory when secure is true");
  }
  r.finish();
}

}  // namespace amr::config
