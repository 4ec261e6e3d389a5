#pragma once
// A real amr-traffic-server process for the multi-process tests, and its control socket.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>

#include "amr/traffic/control_channel.hpp"
#include "child_process.hpp"

namespace amr::test {

/// The server's `amr ctl status` text, or "error ..." when it does not answer.
inline std::string control_status(const std::string& socket) {
  auto r = traffic::control_request(socket, "status", std::chrono::milliseconds(2000));
  return r ? *r : "error " + r.error().message;
}

/// True once the status text contains `needle` (polled every 100 ms up to `timeout`).
inline bool control_status_eventually(const std::string& socket, const std::string& needle,
                                      std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (control_status(socket).find(needle) != std::string::npos) {
      return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

/// Starts `binary --config traffic_yaml` and returns once its control socket answers; a test
/// failure when it does not within `timeout`.
inline std::unique_ptr<ChildProcess> start_traffic_server(const std::string& binary,
                                                          const std::filesystem::path& traffic_yaml,
                                                          const std::string& socket,
                                                          std::chrono::milliseconds timeout) {
  auto server = std::make_unique<ChildProcess>(
      std::vector<std::string>{binary, "--config", traffic_yaml.string()});
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (traffic::control_request(socket, "status", std::chrono::milliseconds(200)).ok()) {
      return server;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ADD_FAILURE() << "amr-traffic-server did not come up";
  return server;
}

}  // namespace amr::test
