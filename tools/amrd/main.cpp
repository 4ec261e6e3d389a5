// amrd --config robot.yaml --robot ID [--can IF|virtual] ...: the robot daemon (docs/amrd.md).
#include <atomic>
#include <csignal>
#include <iostream>
#include <string>
#include <vector>

#include "amr/config/config_error.hpp"
#include "args.hpp"
#include "daemon_log.hpp"
#include "daemon_options.hpp"
#include "robot_daemon.hpp"

namespace {

std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};
std::atomic<bool> g_reload{false};

extern "C" void on_signal(int sig) {
  g_signal.store(sig);
  g_stop.store(true);
}

extern "C" void on_hangup(int) {
  g_reload.store(true);
}

}  // namespace

int main(int argc, char** argv) {
  static_assert(std::atomic<bool>::is_always_lock_free, "signal handler stores must be lock-free");
  const std::vector<std::string> words(argv + 1, argv + argc);
  for (const auto& w : words) {
    if (w == "--help" || w == "-h") {
      std::cout << amr::tools::kDaemonUsage;
      return 0;
    }
  }
  amr::tools::DaemonOptions options;
  try {
    options = amr::tools::parse_daemon_options(words);
  } catch (const amr::tools::UsageError& e) {
    std::cerr << "amrd: " << e.what() << "\n" << amr::tools::kDaemonUsage;
    return 2;
  } catch (const amr::config::ConfigError& e) {
    std::cerr << "amrd: " << e.what() << "\n";
    return 1;
  }
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);
  struct sigaction hup {};
  hup.sa_handler = on_hangup;
  sigemptyset(&hup.sa_mask);
  ::sigaction(SIGHUP, &hup, nullptr);
  std::signal(SIGPIPE, SIG_IGN);
  const int rc = amr::tools::run_robot_daemon(options, g_stop, g_reload);
  if (const int sig = g_signal.load(); sig != 0) {
    amr::tools::daemon_log("exit %d after %s", rc, sig == SIGINT ? "SIGINT" : "SIGTERM");
  }
  return rc;
}
