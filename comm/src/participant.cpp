#include "amr/comm/participant.hpp"

#include <charconv>
#include <cstdlib>
#include <system_error>

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/builtin/data/ParticipantProxyData.h>
#include <fastdds/rtps/common/Locator.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>

#include "shm_unicast.hpp"

namespace amr::comm {
namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

namespace {

constexpr std::uint32_t kInitialPeersRange = 32;  // participants per host and domain
/// [bytes] 1500-byte Ethernet MTU minus IP and UDP headers, rounded down.
constexpr std::uint32_t kNetworkMaxMessageSize = 1400;

/// Fast DDS 2.9 delivers builtin liveliness (WLP) messages between two participants of one
/// process directly (intra-process), and each participant's event thread does so while holding
/// its own PDP mutex and then taking the other's: when both assert liveliness at the same
/// moment they deadlock (ABBA; eProsima/Fast-DDS#1950, fixed upstream by PR #3115). The stuck
/// participants stop announcing, the traffic server drops them when their 3 s lease ends and
/// marks the robot LOST, and no later pose arrives. Seen in `amr latency` (two robot
/// participants in one process) under heavy load; `amr sim --comm dds` and the integration
/// tests put several participants in one process too. With intra-process delivery off, samples
/// between participants of one process take shared memory / UDP as between processes, and no
/// thread ever holds two participants' mutexes. Process-wide; set before every participant.
void disable_intraprocess_delivery() {
  using eprosima::fastrtps::xmlparser::XMLProfileManager;
  auto settings = XMLProfileManager::library_settings();
  if (settings.intraprocess_delivery != eprosima::fastrtps::INTRAPROCESS_OFF) {
    settings.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
    XMLProfileManager::library_settings(settings);
  }
}

core::Error bad(const std::string& field, const std::string& message) {
  return core::make_error(core::ErrorCode::invalid_argument, "comm." + field + ": " + message);
}

bool parse_ipv4(const std::string& text, rtps::Locator_t& loc) {
  if (!rtps::IPLocator::isIPv4(text)) {
    return false;
  }
  loc.kind = LOCATOR_KIND_UDPv4;
  return rtps::IPLocator::setIPv4(loc, text);
}

std::shared_ptr<eprosima::fastdds::rtps::SharedMemTransportDescriptor> shm_transport() {
  auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
  shm->segment_size(kShmSegmentBytes);
  shm->max_message_size(kShmSegmentBytes / 2);
  return shm;
}

std::string file_uri(const std::filesystem::path& p) {
  std::error_code ec;
  const auto abs = std::filesystem::absolute(p, ec);
  return "file://" + (ec ? p : abs).string();
}

ParticipantKey key_of(const rtps::GuidPrefix_t& prefix) {
  ParticipantKey k{};
  for (std::size_t i = 0; i < k.size(); ++i) {
    k[i] = prefix.value[i];
  }
  return k;
}

}  // namespace

/// Records what discovery and authentication say about remote participants, so a sample's
/// writer can be tied to the certificate it authenticated with.
class IdentityTracker final : public dds::DomainParticipantListener {
 public:
  void on_participant_discovery(dds::DomainParticipant* /*self*/,
                                rtps::ParticipantDiscoveryInfo&& info) override {
    const auto key = key_of(info.info.m_guid.guidPrefix);
    if (info.status == rtps::ParticipantDiscoveryInfo::REMOVED_PARTICIPANT ||
        info.status == rtps::ParticipantDiscoveryInfo::DROPPED_PARTICIPANT) {
      std::lock_guard lock(mutex_);
      remotes_.erase(key);
      return;
    }
    const std::string* sn =
        rtps::DataHolderHelper::find_property_value(info.info.identity_token_, "dds.cert.sn");
    RemoteIdentity r;
    {
      std::lock_guard lock(mutex_);
      auto& e = remotes_[key];
      e.key = key;
      e.name = info.info.m_participantName.to_string();
      if (sn != nullptr) {
        e.subject = *sn;
      }
      if (const std::string* ca =
              rtps::DataHolderHelper::find_property_value(info.info.identity_token_, "dds.ca.sn");
          ca != nullptr) {
        e.issuer = *ca;
      }
      // Discovery reports a participant (and the identity it claims) before, and whether or
      // not, it authenticates: only onParticipantAuthentication() decides `authenticated`.
      if (sn == nullptr && !e.authenticated) {
        e.detail = "no identity token: a participant without DDS Security";
      }
      r = e;
    }
    notify(r);
  }

  void onParticipantAuthentication(dds::DomainParticipant* /*self*/,
                                   rtps::ParticipantAuthenticationInfo&& info) override {
    const auto key = key_of(info.guid.guidPrefix);
    RemoteIdentity r;
    {
      std::lock_guard lock(mutex_);
      auto& e = remotes_[key];
      e.key = key;
      if (info.status == rtps::ParticipantAuthenticationInfo::AUTHORIZED_PARTICIPANT) {
        e.authenticated = true;
        e.detail.clear();
      } else {
        e.authenticated = false;
        e.detail =
            "authentication failed (certificate not issued by the site identity CA, expired, "
            "or permissions not signed by the site permissions CA)";
      }
      r = e;
    }
    notify(r);
  }

  std::optional<std::string> subject(const ParticipantKey& key) const {
    std::lock_guard lock(mutex_);
    const auto it = remotes_.find(key);
    if (it == remotes_.end() || !it->second.authenticated || it->second.subject.empty()) {
      return std::nullopt;
    }
    return it->second.subject;
  }

  std::vector<RemoteIdentity> all() const {
    std::lock_guard lock(mutex_);
    std::vector<RemoteIdentity> out;
    for (const auto& [k, v] : remotes_) {
      out.push_back(v);
    }
    return out;
  }

  void set_callback(std::function<void(const RemoteIdentity&)> cb) {
    std::lock_guard lock(callback_mutex_);
    callback_ = std::move(cb);
  }

 private:
  void notify(const RemoteIdentity& r) {
    std::lock_guard lock(callback_mutex_);
    if (callback_) {
      callback_(r);
    }
  }

  mutable std::mutex mutex_;
  std::map<ParticipantKey, RemoteIdentity> remotes_;
  std::mutex callback_mutex_;
  std::function<void(const RemoteIdentity&)> callback_;
};

config::CommConfig effective_comm_config(config::CommConfig config) {
  if (const char* ks = std::getenv(kSecureKeystoreEnv); ks != nullptr && *ks != '\0') {
    config.secure = true;
    config.keystore = ks;
  }
  return config;
}

core::Result<dds::DomainParticipantQos> participant_qos(const config::CommConfig& config,
                                                        const std::string& name) {
  return participant_qos(config, name, name);
}

core::Result<dds::DomainParticipantQos> participant_qos(const config::CommConfig& given,
                                                        const std::string& name,
                                                        const std::string& identity) {
  const config::CommConfig config = effective_comm_config(given);
  if (!config::valid_domain_id(config.domain_id)) {
    return bad("domain_id", std::string("expected ") + config::kDomainIdRange + ", got " +
                                std::to_string(config.domain_id));
  }
  dds::DomainParticipantQos q = dds::PARTICIPANT_QOS_DEFAULT;
  q.name(name);
  q.transport().use_builtin_transports = false;
  auto& builtin = q.wire_protocol().builtin;
  auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
  udp->maxInitialPeersRange = kInitialPeersRange;
  // Large grids are fragmented; bigger socket buffers keep a burst of fragments from being
  // dropped by the kernel (loss is repaired, but costs heartbeat rounds).
  udp->sendBufferSize = 4U * 1024U * 1024U;
  udp->receiveBufferSize = 4U * 1024U * 1024U;

  const auto shm = shm_transport();
  // User data: shared memory on a port of this participant's own (shm_unicast.hpp: why), UDP on
  // the well-known port of its participant id (port 0), on every allowed interface.
  auto& user_unicast = q.wire_protocol().default_unicast_locator_list;
  user_unicast.push_back(fresh_shm_unicast_locator(*shm));
  if (config.transport == "local") {
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    q.transport().user_transports.push_back(shm);
    q.transport().user_transports.push_back(udp);
    rtps::Locator_t loopback;
    parse_ipv4("127.0.0.1", loopback);
    loopback.port = 0;  // 0: the well-known port of each participant id
    user_unicast.push_back(loopback);
    builtin.metatrafficUnicastLocatorList.push_back(loopback);
    builtin.initialPeersList.push_back(loopback);
    // An empty multicast list with a unicast one set: no multicast at all.
    builtin.metatrafficMulticastLocatorList.clear();
  } else if (config.transport == "network") {
    if (config.interfaces.empty()) {
      return bad("interfaces", "expected at least one interface for transport network");
    }
    for (const auto& iface : config.interfaces) {
      udp->interfaceWhiteList.push_back(iface);
    }
    // Datagrams within one Ethernet frame: a sample larger than this is cut into RTPS
    // fragments, each repaired on its own when lost. With the default (64 KB datagrams cut by
    // IP into ~35 fragments) one lost IP fragment loses the whole datagram; at 10 % loss the
    // 51 KB map got through about 1 try in 40 and a robot waited up to 128 s for it (fault
    // campaign, docs/reliability.md).
    udp->maxMessageSize = kNetworkMaxMessageSize;
    q.transport().user_transports.push_back(shm);
    q.transport().user_transports.push_back(udp);
    rtps::Locator_t any;
    parse_ipv4("0.0.0.0", any);  // every whitelisted interface, as Fast DDS's default would
    any.port = 0;
    user_unicast.push_back(any);
  } else {
    return bad("transport", "expected local or network, got \"" + config.transport + "\"");
  }

  if (!config.discovery_server.empty()) {
    const auto colon = config.discovery_server.rfind(':');
    rtps::Locator_t server_loc;
    unsigned port = 0;
    const std::string host = config.discovery_server.substr(0, colon);
    const std::string port_text =
        colon == std::string::npos ? "" : config.discovery_server.substr(colon + 1);
    const auto r = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
    if (colon == std::string::npos || r.ec != std::errc{} || port == 0 || port > 65535 ||
        !parse_ipv4(host, server_loc)) {
      return bad("discovery_server",
                 "expected \"IPv4:port\", got \"" + config.discovery_server + "\"");
    }
    server_loc.port = port;
    rtps::RemoteServerAttributes server;
    rtps::get_server_client_default_guidPrefix(0, server.guidPrefix);
    server.metatrafficUnicastLocatorList.push_back(server_loc);
    builtin.discovery_config.discoveryProtocol = rtps::DiscoveryProtocol_t::CLIENT;
    builtin.discovery_config.m_DiscoveryServers.push_back(server);
    builtin.initialPeersList.clear();
  }
  // Robots come and go: notice a vanished participant within ~3 s.
  builtin.discovery_config.leaseDuration = eprosima::fastrtps::Duration_t(3, 0);
  builtin.discovery_config.leaseDuration_announcementperiod =
      eprosima::fastrtps::Duration_t(0, 500'000'000);
  if (config.secure) {
    if (config.keystore.empty()) {
      return bad("keystore", "expected a keystore directory when secure is true");
    }
    auto files = find_keystore(config.keystore, identity.empty() ? name : identity);
    if (!files) {
      return files.error();
    }
    auto& props = q.properties().properties();
    props.emplace_back("dds.sec.auth.plugin", "builtin.PKI-DH");
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_ca", file_uri(files->identity_ca));
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.identity_certificate",
                       file_uri(files->certificate));
    props.emplace_back("dds.sec.auth.builtin.PKI-DH.private_key", file_uri(files->private_key));
    props.emplace_back("dds.sec.access.plugin", "builtin.Access-Permissions");
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions_ca",
                       file_uri(files->permissions_ca));
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.governance",
                       file_uri(files->governance));
    props.emplace_back("dds.sec.access.builtin.Access-Permissions.permissions",
                       file_uri(files->permissions));
    props.emplace_back("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
  }
  return q;
}

Participant::Participant(dds::DomainParticipant* p, int domain_id,
                         std::unique_ptr<IdentityTracker> identities)
    : identities_(std::move(identities)), participant_(p), domain_id_(domain_id) {}

core::Result<std::shared_ptr<Participant>> Participant::create(const config::CommConfig& given,
                                                               const std::string& name,
                                                               const std::string& identity) {
  const config::CommConfig config = effective_comm_config(given);
  const std::string who = identity.empty() ? name : identity;
  auto qos = participant_qos(config, name, who);
  if (!qos) {
    return qos.error();
  }
  auto* factory = dds::DomainParticipantFactory::get_instance();
  disable_intraprocess_delivery();
  std::unique_ptr<IdentityTracker> tracker;
  if (config.secure) {
    tracker = std::make_unique<IdentityTracker>();
  }
  dds::DomainParticipant* p = factory->create_participant(
      static_cast<dds::DomainId_t>(config.domain_id), *qos, tracker.get(),
      tracker ? dds::StatusMask::none() : dds::StatusMask::all());
  if (p == nullptr) {
    std::string why = "Fast DDS refused to create participant '" + name + "' on domain " +
                      std::to_string(config.domain_id);
    if (config.secure) {
      why += " with DDS Security (identity \"" + who + "\" in keystore " + config.keystore +
             "): its certificate may be expired or not issued by the keystore's identity CA, or "
             "a document not signed by its permissions CA";
    }
    return core::make_error(core::ErrorCode::io_error, why);
  }
  std::shared_ptr<Participant> owner(new Participant(p, config.domain_id, std::move(tracker)));
  owner->name_ = name;
  owner->ros2_face_ = config.ros2.enabled;
  owner->publisher_ = p->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  owner->subscriber_ = p->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (owner->publisher_ == nullptr || owner->subscriber_ == nullptr) {
    return core::make_error(core::ErrorCode::io_error,
                            "Fast DDS refused a publisher / subscriber for '" + name + "'");
  }
  return owner;
}

core::Result<dds::Topic*> Participant::topic(const std::string& name, dds::TypeSupport type) {
  std::lock_guard lock(mutex_);
  const std::string type_name = type.get_type_name();
  if (const auto it = topics_.find(name); it != topics_.end()) {
    // One name never carries two types: a sample would be decoded as the other one.
    if (it->second->get_type_name() != type_name) {
      std::string what = "topic ";
      what.append(name)
          .append(" already carries ")
          .append(it->second->get_type_name())
          .append(" in this participant; refused for ")
          .append(type_name);
      return core::make_error(core::ErrorCode::invalid_argument, what);
    }
    return it->second;
  }
  if (participant_->find_type(type_name).empty() &&
      type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
    return core::make_error(core::ErrorCode::io_error, "cannot register type " + type_name);
  }
  dds::Topic* t = participant_->create_topic(name, type_name, dds::TOPIC_QOS_DEFAULT);
  if (t == nullptr) {
    return core::make_error(core::ErrorCode::io_error, "cannot create topic " + name);
  }
  topics_[name] = t;
  return t;
}

std::optional<std::string> Participant::authenticated_subject(const ParticipantKey& key) const {
  return identities_ ? identities_->subject(key) : std::nullopt;
}

std::vector<RemoteIdentity> Participant::remote_identities() const {
  return identities_ ? identities_->all() : std::vector<RemoteIdentity>{};
}

void Participant::on_identity(std::function<void(const RemoteIdentity&)> callback) {
  if (identities_) {
    identities_->set_callback(std::move(callback));
  }
}

Participant::~Participant() {
  participant_->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

}  // namespace amr::comm
