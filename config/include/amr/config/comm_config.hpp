#pragma once

#include <string>
#include <vector>

namespace amr::config {

class MapReader;

/// How a participant reaches the DDS domain (see DESIGN.md, DDS topics).
struct CommConfig {
  int domain_id = 0;  ///< 0..232
  /// "local": shared memory + UDPv4 on 127.0.0.1 only; "network": the interfaces below.
  std::string transport = "local";
  std::vector<std::string> interfaces;  ///< for "network": IPv4 addresses or interface names
  std::string discovery_server;         ///< "host:port" of a Fast DDS discovery server, or empty
  bool secure = false;                  ///< DDS Security (see the secure-fleet issue)
  std::string keystore;                 ///< keystore directory when secure
  bool operator==(const CommConfig&) const = default;
};

void read_section(MapReader& reader, CommConfig& config);

}  // namespace amr::config
