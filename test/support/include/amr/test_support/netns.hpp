#pragma once

namespace amr::test_support {

/// Multi-process DDS tests keep their traffic in a private network namespace when they may
/// create one (root, iproute2): re-runs this test binary inside `ip netns exec` with only its
/// loopback up and a private /dev/shm (Fast DDS's shared-memory transport), and returns that
/// run's exit status. Returns -1 when the caller should go on in
/// this process (already inside, or no namespace available: the host loopback is used, which
/// the local transport profile keeps to 127.0.0.1 and shared memory).
int rerun_in_private_netns(int argc, char** argv);

}  // namespace amr::test_support
