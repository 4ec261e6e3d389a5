#pragma once

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>

#include "amr/comm/security.hpp"
#include "amr/comm/topics.hpp"
#include "amr/config/comm_config.hpp"
#include "amr/core/result.hpp"

namespace amr::comm {

/// [bytes] shared-memory segment per participant: room for a 2000 x 2000 16-bit lane mask
/// (8 MB) plus headroom, so a whole grid fits in one segment.
inline constexpr std::uint32_t kShmSegmentBytes = 24U * 1024U * 1024U;

/// Participant QoS for a transport profile (DESIGN.md):
///   local:   shared memory + UDPv4 on 127.0.0.1 only, no multicast; discovery by unicast to
///            the well-known ports of 127.0.0.1 (initial peers);
///   network: UDPv4 on the configured interfaces (IPv4 addresses) + shared memory for
///            processes on the same host;
///   discovery_server "host:port": the participant is a client of that Fast DDS discovery
///            server (`fastdds discovery -i 0 -l host -p port`) instead of simple discovery.
/// Errors (bad profile, bad address) name the field.
core::Result<eprosima::fastdds::dds::DomainParticipantQos> participant_qos(
    const config::CommConfig& config, const std::string& name);
/// As above; when `config` is secure (or AMR_SECURE_KEYSTORE is set) the DDS Security plugins
/// are configured with `identity`'s files from the keystore (security.hpp): PKI-DH
/// authentication, Access-Permissions, AES-GCM-GMAC. A missing file names comm.keystore.
core::Result<eprosima::fastdds::dds::DomainParticipantQos> participant_qos(
    const config::CommConfig& config, const std::string& name, const std::string& identity);

/// `config` with the AMR_SECURE_KEYSTORE override applied (security on, that keystore).
config::CommConfig effective_comm_config(config::CommConfig config);

class IdentityTracker;

/// Owns a DomainParticipant; deletes its entities and itself on destruction.
class Participant {
 public:
  /// `identity` names the keystore identity when secure (default: `name`).
  static core::Result<std::shared_ptr<Participant>> create(const config::CommConfig& config,
                                                           const std::string& name,
                                                           const std::string& identity = {});
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  eprosima::fastdds::dds::DomainParticipant* get() const noexcept { return participant_; }
  int domain_id() const noexcept { return domain_id_; }
  /// The name given to create() (the participant name other processes discover).
  const std::string& name() const noexcept { return name_; }

  /// True when the process's comm.ros2 is on: the ROS 2 types own /map and /<robot>/scan.
  bool ros2_face() const noexcept { return ros2_face_; }
  /// The DDS name of `topic` for this participant (moved under /amr while the ROS 2 face is on).
  std::string topic_name(Topic topic, std::string_view robot_id = {}) const {
    return dds_name(topic, robot_id, ros2_face_);
  }

  /// The topic of that name, created (and its type registered) on first use. Start-up only.
  core::Result<eprosima::fastdds::dds::Topic*> topic(const std::string& name,
                                                     eprosima::fastdds::dds::TypeSupport type);
  eprosima::fastdds::dds::Publisher* publisher() const noexcept { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const noexcept { return subscriber_; }

  /// True when DDS Security is on for this participant.
  bool secure() const noexcept { return identities_ != nullptr; }
  /// The authenticated certificate subject of the remote participant `key`; nullopt when it is
  /// unknown or not (yet) authenticated. Always nullopt when not secure.
  std::optional<std::string> authenticated_subject(const ParticipantKey& key) const;
  /// Every remote participant seen so far (secure only), authenticated or rejected.
  std::vector<RemoteIdentity> remote_identities() const;
  /// Called (on a Fast DDS thread) when a remote participant is authenticated or rejected.
  /// Set once, right after create().
  void on_identity(std::function<void(const RemoteIdentity&)> callback);

 private:
  Participant(eprosima::fastdds::dds::DomainParticipant* p, int domain_id,
              std::unique_ptr<IdentityTracker> identities);
  std::unique_ptr<IdentityTracker> identities_;  // outlives participant_ (deleted first)
  eprosima::fastdds::dds::DomainParticipant* participant_;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  int domain_id_;
  std::string name_;
  bool ros2_face_ = false;
  std::mutex mutex_;
  std::map<std::string, eprosima::fastdds::dds::Topic*> topics_;
};

}  // namespace amr::comm
