#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>

#include "amr/core/result.hpp"

namespace amr::traffic {

/// The operator's line protocol to a running traffic server (`amr ctl`), over a Unix stream
/// socket: one request line ("status", "release REGION", "reload"), one reply text, then the
/// server closes the connection. Replies start with "ok" or "error".
class ControlServer {
 public:
  using Handler = std::function<std::string(const std::string& request)>;

  /// Binds `path` (an old socket file there is replaced). Start-up only.
  static core::Result<ControlServer> open(const std::filesystem::path& path);
  ControlServer(ControlServer&& other) noexcept;
  ControlServer& operator=(ControlServer&&) = delete;
  ControlServer(const ControlServer&) = delete;
  ~ControlServer();

  /// Waits up to `timeout` for a connection and serves at most one request with `handler`.
  /// Also returns as soon as `wake_fd` (>= 0, e.g. an eventfd) is readable; it is not read.
  void poll(std::chrono::milliseconds timeout, const Handler& handler, int wake_fd = -1);
  const std::filesystem::path& path() const noexcept { return path_; }

 private:
  ControlServer(int fd, std::filesystem::path path) : fd_(fd), path_(std::move(path)) {}
  int fd_ = -1;
  std::filesystem::path path_;
};

/// Sends one request and returns the reply text (io_error when no server listens).
core::Result<std::string> control_request(const std::filesystem::path& path,
                                          const std::string& request,
                                          std::chrono::milliseconds timeout);

}  // namespace amr::traffic
