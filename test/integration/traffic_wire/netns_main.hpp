#pragma once
// main() for the multi-process DDS tests of this folder: as root (with iproute2) the test
// re-executes itself inside a fresh network namespace with only loopback up, so nothing it
// sends can leave the machine or meet other tests; otherwise it runs on the host loopback
// (local transport profile: shared memory + 127.0.0.1 only).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace amr::test {

/// Fast DDS 2.9.1 trips ASan's new-delete-type-mismatch inside the library on every
/// DataReader deletion (see test/unit/comm/asan_fastdds_options.cpp): the child processes
/// (amr, amr-traffic-server) inherit this option; every other check stays on.
inline void allow_fastdds_under_asan() {
  const char* current = std::getenv("ASAN_OPTIONS");
  std::string options = current == nullptr ? "" : current;
  if (options.find("new_delete_type_mismatch") == std::string::npos) {
    options += std::string(options.empty() ? "" : ":") + "new_delete_type_mismatch=0";
    ::setenv("ASAN_OPTIONS", options.c_str(), 1);
  }
}

inline int run_tests_in_netns(int argc, char** argv) {
  allow_fastdds_under_asan();
  if (std::getenv("AMR_IN_NETNS") == nullptr && ::geteuid() == 0) {
    const std::string ns = "amr_tw_" + std::to_string(::getpid());
    if (std::system(("ip netns add " + ns + " 2>/dev/null").c_str()) == 0) {
      std::string cmd = "ip netns exec " + ns + " sh -c 'ip link set lo up && AMR_IN_NETNS=1";
      for (int i = 0; i < argc; ++i) {
        cmd += std::string(" \"") + argv[i] + "\"";
      }
      cmd += "'";
      const int rc = std::system(cmd.c_str());
      (void)std::system(("ip netns del " + ns).c_str());
      return WIFEXITED(rc) ? WEXITSTATUS(rc) : 1;
    }
    std::fprintf(stderr, "note: no network namespace available, using the host loopback\n");
  }
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}

}  // namespace amr::test
