#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "amr/comm/topics.hpp"
#include "amr/core/result.hpp"

namespace amr::comm {

/// How DDS Security protects a topic's samples (governance `data_protection_kind`).
enum class Protection : std::uint8_t {
  sign,     ///< origin-authenticated and tamper-evident, readable on the wire (poses, map)
  encrypt,  ///< AES-GCM encrypted and authenticated (tickets, replies, masks, region state)
};

/// Who may write a topic (permissions documents).
enum class TopicWriter : std::uint8_t {
  server,      ///< only the traffic server's identity
  robot_self,  ///< each robot its own instance of the topic (`/<robot>/pose`)
  any_robot,   ///< every robot (`/ticket`: the server checks robot id == identity, see below)
  /// the server, one instance per robot, which only that robot may read (`/<robot>/fleet`)
  server_to_robot,
  /// the robot's own inputs from ROS 2 nodes on the robot (its lidar driver, a static
  /// transform publisher; ROS 2 face): written and read under the robot's identity
  robot_input,
};

/// One row of the secure topic table: the DESIGN.md topic table plus its protection.
struct TopicSecurity {
  Topic topic;
  Protection protection;
  TopicWriter writer;
};

/// Every topic of DESIGN.md and of the ROS 2 face (default names) with its protection and
/// writer; governance and permissions are
/// generated from this table, so a new topic cannot be forgotten by a hand-written document.
std::span<const TopicSecurity> secure_topic_table() noexcept;

/// The DDS topic of the raw latency probe that measures `like`'s cost ("rt/amr_latency_probe/
/// ticket"); it is protected as `like` is, so the probe measures that topic's security cost.
std::string latency_probe_topic(Topic like);

/// The governance document (XML, unsigned) for domains 0..232: authentication required,
/// discovery and liveliness encrypted, per-topic read / write access control and protection
/// from secure_topic_table(); anything else is denied.
std::string governance_xml();

/// [s since the Unix epoch] validity of a permissions grant.
struct GrantValidity {
  std::int64_t not_before_s = 0;
  std::int64_t not_after_s = 0;
};

/// The permissions document (XML, unsigned) of robot `robot_id` whose certificate subject is
/// `subject` (RFC 2253, "CN=amr_a,O=AMR Site"): publish its own pose and /ticket, subscribe to
/// what robots read; default DENY.
std::string robot_permissions_xml(std::string_view subject, std::string_view robot_id,
                                  GrantValidity validity);
/// The traffic server's permissions: publish maps, masks, regions, /multi_robot, ticket
/// replies and region state; subscribe to every robot's pose and /ticket; the latency probe
/// topics both ways (the probe runs as the server identity). Default DENY.
std::string server_permissions_xml(std::string_view subject, GrantValidity validity);

/// The identity the traffic server's participant uses (keystore `identities/<name>/`).
inline constexpr std::string_view kServerIdentity = "amr_traffic_server";

/// The files of one participant's secure profile inside a keystore directory (written by
/// `amr keystore`, read by the participant factory):
///   DIR/ca/identity_ca.pem, DIR/ca/permissions_ca.pem, DIR/governance.p7s,
///   DIR/identities/<identity>/{cert.pem, key.pem, permissions.p7s}
struct KeystorePaths {
  std::filesystem::path identity_ca;
  std::filesystem::path permissions_ca;
  std::filesystem::path governance;
  std::filesystem::path certificate;
  std::filesystem::path private_key;
  std::filesystem::path permissions;
};
KeystorePaths keystore_paths(const std::filesystem::path& keystore, std::string_view identity);
/// keystore_paths() after checking that every file exists; the error names the field
/// (comm.keystore), the missing file and the `amr keystore` command that creates it.
core::Result<KeystorePaths> find_keystore(const std::filesystem::path& keystore,
                                          std::string_view identity);

/// Environment variable that switches DDS Security on for every participant of a process (and
/// its children) with that keystore, whatever the YAML says; it can only turn security on.
/// Used to run unchanged multi-process tests with security, and by systemd units.
inline constexpr const char* kSecureKeystoreEnv = "AMR_SECURE_KEYSTORE";

/// The 12-byte GUID prefix of a remote participant (the participant part of a writer's GUID).
using ParticipantKey = std::array<std::uint8_t, 12>;

/// What the secure participant learnt about a remote participant.
struct RemoteIdentity {
  ParticipantKey key{};
  std::string name;     ///< the participant name it announced (not authenticated)
  std::string subject;  ///< certificate subject from its identity token ("" if none)
  std::string issuer;   ///< the CA subject its identity token names (claimed)
  bool authenticated = false;
  std::string detail;  ///< why it was rejected, when it was
};

}  // namespace amr::comm
