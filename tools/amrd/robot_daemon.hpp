#pragma once

#include <atomic>

#include "daemon_options.hpp"

namespace amr::tools {

/// Runs the robot until `stop` becomes true (SIGINT / SIGTERM), then stops it cleanly; a
/// true `reload` (SIGHUP) re-reads the --dwa file. Returns the exit status: 0 after a clean
/// stop, 1 when start-up failed (the reason logged).
int run_robot_daemon(const DaemonOptions& options, const std::atomic<bool>& stop,
                     std::atomic<bool>& reload);

}  // namespace amr::tools
