#pragma once

#include <cstdint>

#include <fastdds/rtps/common/Locator.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>

namespace amr::comm {

/// [port id] first shared-memory port handed out here: above every UDP port, so no participant
/// numbered the default way (a ROS 2 tool, `fastdds` itself) can ever share one with ours.
inline constexpr std::uint32_t kFirstShmPort = 65536U;
/// Participants one process can create before the port ids of its first ones come round again.
inline constexpr std::uint32_t kShmPortsPerProcess = 256U;

/// The shared-memory port for the `sequence`-th participant of process `pid`. Distinct for every
/// live (pid, sequence) pair with sequence < kShmPortsPerProcess.
std::uint32_t shm_port_for(std::uint32_t pid, std::uint32_t sequence) noexcept;

/// The shared-memory unicast locator for a new participant of this process: a port of its own
/// (shm_port_for(getpid(), n-th call)), with the host part Fast DDS puts in its own locators.
///
/// Why not Fast DDS's default (the port of the lowest free participant id): after `kill -9`, a
/// restarted process takes the dead one's id and so its port. Fast DDS 2.9 finds that port
/// "zombie" and deletes its segment without marking it dead for the peers that still have it
/// mapped (eProsima/Fast-DDS PR #4728, not in Debian's 2.9.1), so a peer can go on pushing
/// into a segment nobody reads. That matches a CI failure of test_integration_server_restart:
/// after the restart the new server heard nothing for 40 s from the three robot processes that
/// had talked to its predecessor, while a participant that had sent nothing before the crash
/// got through at once. Under two CPU hogs that test failed so 1 time in 20 with the default
/// ports (0 in 12 with these); a targeted reproduction (a writer, a reader killed busy or
/// idle, restarted at once or 2.5 s later) did not fail in 24 restarts, so this is a fix by
/// construction: a port no earlier process used leaves the peers nothing stale to write to. Cost:
/// the port files of a killed process (about 10 kB) stay in /dev/shm until `fastdds shm clean`, as
/// its data segment does anyway.
eprosima::fastrtps::rtps::Locator_t fresh_shm_unicast_locator(
    const eprosima::fastdds::rtps::SharedMemTransportDescriptor& shm);

}  // namespace amr::comm
