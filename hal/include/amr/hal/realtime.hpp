#pragma once

#include <string>

namespace amr::hal {

/// What a thread asked for and what the system granted.
struct RealtimeRequest {
  int fifo_priority = 0;     ///< SCHED_FIFO priority 1..99; 0 = stay SCHED_OTHER
  int cpu = -1;              ///< pin to this CPU; -1 = no pinning
  bool lock_memory = false;  ///< mlockall(MCL_CURRENT | MCL_FUTURE)
};

struct RealtimeResult {
  bool fifo = false;
  bool pinned = false;
  bool memory_locked = false;
  /// One line per request the system refused ("SCHED_FIFO 80 not permitted (EPERM): running
  /// SCHED_OTHER"), empty when everything was granted. The caller prints it once.
  std::string refused;
};

/// Applies the request to the calling thread. Never fails hard: where the system does not
/// permit something (no CAP_SYS_NICE, RLIMIT_RTPRIO 0, no CAP_IPC_LOCK), it says so in
/// `refused` and the thread runs normally.
RealtimeResult apply_realtime(const RealtimeRequest& request);

/// Names the calling thread (visible in top / ps -L / gdb); names are cut to 15 characters.
void set_thread_name(const std::string& name);

}  // namespace amr::hal
