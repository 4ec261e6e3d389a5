#include "amr/test_support/netns.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace amr::test_support {

int rerun_in_private_netns(int argc, char** argv) {
  if (std::getenv("AMR_IN_NETNS") != nullptr || ::geteuid() != 0) {
    return -1;
  }
  const std::string ns = "amr_it_" + std::to_string(::getpid());
  if (std::system(("ip netns add " + ns + " 2>/dev/null").c_str()) != 0) {
    std::fprintf(stderr, "note: no network namespace available, using the host loopback\n");
    return -1;
  }
  // `ip netns exec` also gives the child a mount namespace of its own; a fresh tmpfs on
  // /dev/shm there keeps Fast DDS's shared-memory segments and port files private to this
  // test. Segments left by a process that was killed (a timeout, a watchdog, SIGKILL in a
  // destructor) then cannot disturb another test's discovery, and this test's leave nothing.
  std::string cmd = "ip netns exec " + ns +
                    " sh -c 'ip link set lo up && { mount -t tmpfs -o mode=1777 amr_test_shm "
                    "/dev/shm || echo \"note: shared /dev/shm\" >&2; } && AMR_IN_NETNS=1";
  for (int i = 0; i < argc; ++i) {
    cmd += std::string(" \"") + argv[i] + "\"";
  }
  cmd += "'";
  const int rc = std::system(cmd.c_str());
  (void)std::system(("ip netns del " + ns).c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 1;
}

}  // namespace amr::test_support
