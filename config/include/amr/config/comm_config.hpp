#pragma once

#include <string>
#include <vector>

#include "amr/config/ros2_config.hpp"

namespace amr::config {

class MapReader;

/// The DDS domain ids a site may use: 0..232 (RTPS port mapping with the default port base
/// and gain; the last id whose ports fit in 16 bits). The one definition: the YAML loader,
/// every tool's --domain, the participant and the security governance read these.
inline constexpr int kMinDomainId = 0;
inline constexpr int kMaxDomainId = 232;
/// "0..232", for messages.
inline constexpr const char* kDomainIdRange = "0..232";
constexpr bool valid_domain_id(long long id) noexcept {
  return id >= kMinDomainId && id <= kMaxDomainId;
}

/// How a participant reaches the DDS domain (see DESIGN.md, DDS topics).
struct CommConfig {
  int domain_id = 0;  ///< kMinDomainId..kMaxDomainId
  /// "local": shared memory + UDPv4 on 127.0.0.1 only; "network": the interfaces below.
  std::string transport = "local";
  std::vector<std::string> interfaces;  ///< for "network": IPv4 addresses or interface names
  std::string discovery_server;         ///< "host:port" of a Fast DDS discovery server, or empty
  bool secure = false;                  ///< DDS Security (see the secure-fleet issue)
  std::string keystore;                 ///< keystore directory when secure
  Ros2Config ros2;                      ///< the ROS 2 face (off by default)
  bool operator==(const CommConfig&) const = default;
};

/// Which process a `comm` section configures: a robot (robot.yaml) or the traffic server
/// (traffic.yaml: its ROS 2 topics default to the root namespace, no `{robot}`).
enum class CommSide { robot, server };

void read_section(MapReader& reader, CommConfig& config, CommSide side = CommSide::robot);

/// The traffic server's defaults (the ROS 2 namespace at the root).
CommConfig server_comm_defaults();

}  // namespace amr::config
