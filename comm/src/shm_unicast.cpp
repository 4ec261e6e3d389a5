#include "shm_unicast.hpp"

#include <unistd.h>

#include <atomic>
#include <memory>

#include <fastdds/rtps/transport/TransportInterface.h>

namespace amr::comm {

namespace {
/// pid_max on 64-bit Linux is at most 2^22: every pid fits, and the largest port stays far below
/// 2^32 (kFirstShmPort + 2^22 * kShmPortsPerProcess = 2^30 + 2^16).
constexpr std::uint32_t kPidSpan = 1U << 22U;
}  // namespace

std::uint32_t shm_port_for(std::uint32_t pid, std::uint32_t sequence) noexcept {
  return kFirstShmPort + (pid % kPidSpan) * kShmPortsPerProcess + sequence % kShmPortsPerProcess;
}

eprosima::fastrtps::rtps::Locator_t fresh_shm_unicast_locator(
    const eprosima::fastdds::rtps::SharedMemTransportDescriptor& shm) {
  static std::atomic<std::uint32_t> sequence{0};
  const auto port = shm_port_for(static_cast<std::uint32_t>(::getpid()), sequence.fetch_add(1U));
  // The transport object only knows how Fast DDS spells a locator of this host (kind, 'U',
  // host id); it is never initialised, so it opens nothing.
  const std::unique_ptr<eprosima::fastdds::rtps::TransportInterface> transport(
      shm.create_transport());
  eprosima::fastdds::rtps::LocatorList list;
  transport->getDefaultUnicastLocators(list, port);
  return *list.begin();
}

}  // namespace amr::comm
