#include "amr/traffic/control_channel.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace amr::traffic {
namespace {

core::Error os_error(const std::filesystem::path& path, const char* what) {
  return core::make_error(core::ErrorCode::io_error,
                          path.string() + ": " + what + ": " + std::strerror(errno));
}

bool make_address(const std::filesystem::path& path, sockaddr_un& addr) {
  std::memset(&addr, 0, sizeof addr);
  addr.sun_family = AF_UNIX;
  const std::string s = path.string();
  if (s.size() >= sizeof addr.sun_path) {
    return false;
  }
  std::memcpy(addr.sun_path, s.c_str(), s.size() + 1);
  return true;
}

bool wait_for(int fd, short events, std::chrono::milliseconds timeout) {
  pollfd p{fd, events, 0};
  return ::poll(&p, 1, static_cast<int>(timeout.count())) > 0;
}

void write_all(int fd, const std::string& data) {
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::send(fd, data.data() + done, data.size() - done, MSG_NOSIGNAL);
    if (n <= 0) {
      if (n < 0 && errno == EINTR) {
        continue;
      }
      return;
    }
    done += static_cast<std::size_t>(n);
  }
}

}  // namespace

core::Result<ControlServer> ControlServer::open(const std::filesystem::path& path) {
  sockaddr_un addr{};
  if (!make_address(path, addr)) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            path.string() + ": socket path too long");
  }
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    return os_error(path, "socket");
  }
  ::unlink(path.c_str());
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0 ||
      ::listen(fd, 8) != 0) {
    auto e = os_error(path, "bind/listen");
    ::close(fd);
    return e;
  }
  return ControlServer(fd, path);
}

ControlServer::ControlServer(ControlServer&& other) noexcept
    : fd_(other.fd_), path_(std::move(other.path_)) {
  other.fd_ = -1;
}

ControlServer::~ControlServer() {
  if (fd_ >= 0) {
    ::close(fd_);
    ::unlink(path_.c_str());
  }
}

void ControlServer::poll(std::chrono::milliseconds timeout, const Handler& handler, int wake_fd) {
  pollfd p[2] = {{fd_, POLLIN, 0}, {wake_fd, POLLIN, 0}};  // a negative fd is ignored
  if (::poll(p, 2, static_cast<int>(timeout.count())) <= 0 || (p[0].revents & POLLIN) == 0) {
    return;
  }
  const int client = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
  if (client < 0) {
    return;
  }
  std::string request;
  char buf[512];
  // A slow or silent client cannot hold the server: 500 ms for the request line.
  while (request.find('\n') == std::string::npos && request.size() < 4096 &&
         wait_for(client, POLLIN, std::chrono::milliseconds(500))) {
    const ssize_t n = ::recv(client, buf, sizeof buf, 0);
    if (n <= 0) {
      break;
    }
    request.append(buf, static_cast<std::size_t>(n));
  }
  if (const auto nl = request.find('\n'); nl != std::string::npos) {
    request.resize(nl);
  }
  write_all(client, handler(request));
  ::close(client);
}

core::Result<std::string> control_request(const std::filesystem::path& path,
                                          const std::string& request,
                                          std::chrono::milliseconds timeout) {
  sockaddr_un addr{};
  if (!make_address(path, addr)) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            path.string() + ": socket path too long");
  }
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    return os_error(path, "socket");
  }
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) != 0) {
    auto e = os_error(path, "connect (is amr-traffic-server running?)");
    ::close(fd);
    return e;
  }
  write_all(fd, request + "\n");
  std::string reply;
  char buf[4096];
  while (wait_for(fd, POLLIN, timeout)) {
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) {
      break;
    }
    reply.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  if (reply.empty()) {
    return core::make_error(core::ErrorCode::timeout, path.string() + ": no reply");
  }
  return reply;
}

}  // namespace amr::traffic
