#pragma once

#include <sys/types.h>

#include <optional>

namespace amr::tools::fleet_load {

/// A process's CPU time and resident memory, from its own /proc files.
struct ProcUsage {
  double cpu_s = 0.0;   ///< [s] user + system time so far (/proc/<pid>/stat utime + stime)
  double rss_mb = 0.0;  ///< [MiB] VmRSS (/proc/<pid>/status)
};

/// nullopt when the process is gone or its files do not parse.
std::optional<ProcUsage> read_proc_usage(pid_t pid);

/// [MiB] /proc/meminfo MemAvailable; nullopt when it cannot be read.
std::optional<double> mem_available_mb();

/// [MiB] this process's VmRSS (0 when unreadable).
double own_rss_mb();

}  // namespace amr::tools::fleet_load
