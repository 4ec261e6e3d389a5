#include "amr/comm/participant.hpp"

#include <charconv>

#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/common/Locator.h>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

namespace amr::comm {
namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

namespace {

constexpr std::uint32_t kInitialPeersRange = 32;  // participants per host and domain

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

}  // namespace

core::Result<dds::DomainParticipantQos> participant_qos(const config::CommConfig& config,
                                                        const std::string& name) {
  if (config.domain_id < 0 || config.domain_id > 232) {
    return bad("domain_id", "expected 0..232, got " + std::to_string(config.domain_id));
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

  if (config.transport == "local") {
    udp->interfaceWhiteList.emplace_back("127.0.0.1");
    q.transport().user_transports.push_back(shm_transport());
    q.transport().user_transports.push_back(udp);
    rtps::Locator_t loopback;
    parse_ipv4("127.0.0.1", loopback);
    loopback.port = 0;  // 0: the well-known port of each participant id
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
    q.transport().user_transports.push_back(shm_transport());
    q.transport().user_transports.push_back(udp);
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
  return q;
}

core::Result<std::shared_ptr<Participant>> Participant::create(const config::CommConfig& config,
                                                               const std::string& name) {
  auto qos = participant_qos(config, name);
  if (!qos) {
    return qos.error();
  }
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipant* p =
      factory->create_participant(static_cast<dds::DomainId_t>(config.domain_id), *qos);
  if (p == nullptr) {
    return core::make_error(core::ErrorCode::io_error, "Fast DDS refused to create participant '" +
                                                           name + "' on domain " +
                                                           std::to_string(config.domain_id));
  }
  std::shared_ptr<Participant> owner(new Participant(p, config.domain_id));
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
  if (const auto it = topics_.find(name); it != topics_.end()) {
    return it->second;
  }
  const std::string type_name = type.get_type_name();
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

Participant::~Participant() {
  participant_->delete_contained_entities();
  dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

}  // namespace amr::comm
