#include "amr/hal/socket_can_bus.hpp"

#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

namespace amr::hal {
namespace {

std::int64_t clock_ns(clockid_t id) noexcept {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

core::Error os_error(const std::string& what, int err) {
  return core::make_error(core::ErrorCode::io_error, what + ": " + std::strerror(err));
}

}  // namespace

core::Result<std::unique_ptr<SocketCanBus>> SocketCanBus::open(const std::string& interface) {
  if (interface.empty() || interface.size() >= IFNAMSIZ) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            "CAN interface name must have 1.." + std::to_string(IFNAMSIZ - 1) +
                                " characters, got \"" + interface + "\"");
  }
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) {
    const int err = errno;
    if (err == EAFNOSUPPORT || err == EPROTONOSUPPORT || err == EINVAL) {
      return core::make_error(core::ErrorCode::not_supported,
                              "AF_CAN not supported by this kernel (socket(PF_CAN, SOCK_RAW, "
                              "CAN_RAW): " +
                                  std::string(std::strerror(err)) +
                                  "); load the can and can-raw modules, or run under "
                                  "scripts/hil-vm");
    }
    return os_error("socket(PF_CAN) for " + interface, err);
  }
  auto fail = [&](core::Error e) -> core::Result<std::unique_ptr<SocketCanBus>> {
    ::close(fd);
    return e;
  };
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, interface.c_str(), IFNAMSIZ - 1);
  if (::ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
    const int err = errno;
    if (err == ENODEV) {
      return fail(core::make_error(core::ErrorCode::not_found,
                                   "CAN interface \"" + interface + "\" does not exist"));
    }
    return fail(os_error("SIOCGIFINDEX " + interface, err));
  }
  const can_err_mask_t err_mask = CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_PROT | CAN_ERR_ACK |
                                  CAN_ERR_BUSOFF | CAN_ERR_BUSERROR | CAN_ERR_RESTARTED;
  const int on = 1;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof err_mask) < 0 ||
      ::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) < 0 ||
      ::setsockopt(fd, SOL_SOCKET, SO_TIMESTAMP, &on, sizeof on) < 0) {
    return fail(os_error("setsockopt on " + interface, errno));
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifr.ifr_ifindex;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) < 0) {
    return fail(os_error("bind " + interface, errno));
  }
  return std::unique_ptr<SocketCanBus>(new SocketCanBus(fd, interface));
}

SocketCanBus::SocketCanBus(int fd, std::string interface)
    : fd_(fd), interface_(std::move(interface)) {}

SocketCanBus::~SocketCanBus() {
  ::close(fd_);
}

SendStatus SocketCanBus::send(const CanFrame& frame) noexcept {
  const bool id_ok = frame.extended ? frame.id <= CAN_EFF_MASK : frame.id <= CAN_SFF_MASK;
  if (frame.dlc > 8 || !id_ok) {
    counters_.tx_dropped.fetch_add(1, std::memory_order_relaxed);
    return SendStatus::invalid;
  }
  const BusState st = state();
  if (st == BusState::bus_off || st == BusState::down) {
    counters_.tx_dropped.fetch_add(1, std::memory_order_relaxed);
    return SendStatus::bus_off;
  }
  can_frame cf{};
  cf.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0u) | (frame.rtr ? CAN_RTR_FLAG : 0u);
  cf.can_dlc = frame.dlc;
  std::memcpy(cf.data, frame.data.data(), 8);
  const ssize_t n = ::write(fd_, &cf, sizeof cf);
  if (n == static_cast<ssize_t>(sizeof cf)) {
    counters_.tx_frames.fetch_add(1, std::memory_order_relaxed);
    return SendStatus::ok;
  }
  const int err = n < 0 ? errno : EIO;
  counters_.tx_dropped.fetch_add(1, std::memory_order_relaxed);
  if (err == ENOBUFS || err == EAGAIN) {
    counters_.enobufs.fetch_add(1, std::memory_order_relaxed);
    return SendStatus::queue_full;
  }
  if (err == ENETDOWN || err == ENXIO) {
    state_.store(BusState::down, std::memory_order_release);
    return SendStatus::bus_off;
  }
  counters_.io_errors.fetch_add(1, std::memory_order_relaxed);
  return SendStatus::io_error;
}

void SocketCanBus::handle_error_frame(const CanFrame& f) noexcept {
  counters_.error_frames.fetch_add(1, std::memory_order_relaxed);
  if ((f.id & CAN_ERR_BUSOFF) != 0) {
    if (state() != BusState::bus_off) {
      counters_.bus_off_events.fetch_add(1, std::memory_order_relaxed);
    }
    state_.store(BusState::bus_off, std::memory_order_release);
    return;
  }
  if ((f.id & CAN_ERR_RESTARTED) != 0) {
    state_.store(BusState::error_active, std::memory_order_release);
    return;
  }
  if ((f.id & CAN_ERR_CRTL) != 0 && f.dlc >= 2) {
    const std::uint8_t c = f.data[1];
    if ((c & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE)) != 0) {
      state_.store(BusState::error_passive, std::memory_order_release);
    } else if ((c & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING)) != 0) {
      state_.store(BusState::error_warning, std::memory_order_release);
    } else if ((c & CAN_ERR_CRTL_ACTIVE) != 0) {
      state_.store(BusState::error_active, std::memory_order_release);
    }
  }
}

ReceiveStatus SocketCanBus::receive(CanFrame& out, core::Nanoseconds timeout) noexcept {
  const std::int64_t deadline =
      clock_ns(CLOCK_MONOTONIC) + std::max<std::int64_t>(0, timeout.count());
  for (;;) {
    can_frame cf{};
    iovec iov{&cf, sizeof cf};
    alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timeval)) + CMSG_SPACE(sizeof(std::uint32_t))];
    msghdr msg{};
    msg.msg_iov = &iov;
    msg.msg_iovlen = 1;
    msg.msg_control = control;
    msg.msg_controllen = sizeof control;
    const ssize_t n = ::recvmsg(fd_, &msg, MSG_DONTWAIT);
    if (n < 0) {
      const int err = errno;
      if (err == EINTR) {
        continue;
      }
      if (err == ENETDOWN) {
        state_.store(BusState::down, std::memory_order_release);
        return ReceiveStatus::bus_off;
      }
      if (err != EAGAIN && err != EWOULDBLOCK) {
        counters_.io_errors.fetch_add(1, std::memory_order_relaxed);
        return ReceiveStatus::io_error;
      }
      const std::int64_t left = deadline - clock_ns(CLOCK_MONOTONIC);
      if (left <= 0) {
        return ReceiveStatus::timeout;
      }
      pollfd pfd{fd_, POLLIN, 0};
      const timespec ts{static_cast<time_t>(left / 1'000'000'000),
                        static_cast<long>(left % 1'000'000'000)};
      const int pr = ::ppoll(&pfd, 1, &ts, nullptr);
      if (pr < 0 && errno != EINTR) {
        counters_.io_errors.fetch_add(1, std::memory_order_relaxed);
        return ReceiveStatus::io_error;
      }
      continue;
    }
    if (n != static_cast<ssize_t>(sizeof cf) || cf.can_dlc > 8) {
      counters_.io_errors.fetch_add(1, std::memory_order_relaxed);
      continue;  // a CAN FD frame or a short read: not ours to interpret
    }
    std::int64_t stamp = clock_ns(CLOCK_MONOTONIC);
    for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
      if (c->cmsg_level != SOL_SOCKET) {
        continue;
      }
      if (c->cmsg_type == SO_TIMESTAMP) {
        timeval tv{};
        std::memcpy(&tv, CMSG_DATA(c), sizeof tv);
        const std::int64_t real_ns = static_cast<std::int64_t>(tv.tv_sec) * 1'000'000'000 +
                                     static_cast<std::int64_t>(tv.tv_usec) * 1000;
        stamp = real_ns + (clock_ns(CLOCK_MONOTONIC) - clock_ns(CLOCK_REALTIME));
      } else if (c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t dropped = 0;
        std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
        counters_.rx_dropped.store(dropped, std::memory_order_relaxed);
      }
    }
    CanFrame f;
    f.extended = (cf.can_id & CAN_EFF_FLAG) != 0;
    f.rtr = (cf.can_id & CAN_RTR_FLAG) != 0;
    f.id = cf.can_id & (f.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
    f.dlc = cf.can_dlc;
    std::memcpy(f.data.data(), cf.data, 8);
    f.timestamp = core::Nanoseconds(stamp);
    if ((cf.can_id & CAN_ERR_FLAG) != 0) {
      f.id = cf.can_id & CAN_ERR_MASK;
      handle_error_frame(f);
      continue;
    }
    if (state() == BusState::down) {
      state_.store(BusState::error_active, std::memory_order_release);  // traffic again
    }
    out = f;
    counters_.rx_frames.fetch_add(1, std::memory_order_relaxed);
    return ReceiveStatus::frame;
  }
}

core::Status SocketCanBus::set_filters(std::span<const CanFilter> filters) {
  std::vector<can_filter> kernel;
  kernel.reserve(filters.size());
  for (const CanFilter& f : filters) {
    kernel.push_back(can_filter{f.id, f.mask | CAN_EFF_FLAG | CAN_RTR_FLAG});
  }
  if (kernel.empty()) {
    kernel.push_back(can_filter{0, 0});
  }
  if (::setsockopt(fd_, SOL_CAN_RAW, CAN_RAW_FILTER, kernel.data(),
                   static_cast<socklen_t>(kernel.size() * sizeof(can_filter))) < 0) {
    return os_error("CAN_RAW_FILTER on " + interface_, errno);
  }
  return {};
}

CanBusStats SocketCanBus::stats() const noexcept {
  CanBusStats s;
  s.rx_frames = counters_.rx_frames.load(std::memory_order_relaxed);
  s.tx_frames = counters_.tx_frames.load(std::memory_order_relaxed);
  s.rx_dropped = counters_.rx_dropped.load(std::memory_order_relaxed);
  s.tx_dropped = counters_.tx_dropped.load(std::memory_order_relaxed);
  s.enobufs = counters_.enobufs.load(std::memory_order_relaxed);
  s.error_frames = counters_.error_frames.load(std::memory_order_relaxed);
  s.bus_off_events = counters_.bus_off_events.load(std::memory_order_relaxed);
  s.io_errors = counters_.io_errors.load(std::memory_order_relaxed);
  return s;
}

}  // namespace amr::hal
