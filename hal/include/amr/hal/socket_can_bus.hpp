#pragma once

#include <atomic>
#include <memory>
#include <string>

#include "amr/hal/can_bus.hpp"

namespace amr::hal {

/// A Linux SocketCAN CAN_RAW socket on one interface (can0, vcan0, ...).
///
/// - Kernel acceptance filters (CAN_RAW_FILTER) from set_filters().
/// - Error frames (CAN_RAW_ERR_FILTER: bus-off, controller state, ACK / protocol errors,
///   restarts) update state() and are counted; they are never handed to the caller.
/// - SO_RXQ_OVFL: frames the kernel dropped because our receive queue was full -> rx_dropped.
/// - SO_TIMESTAMP: kernel receive time, converted to CLOCK_MONOTONIC (core::SteadyClock).
/// - Non-blocking I/O; receive() waits with ppoll() for at most its timeout.
/// - ENOBUFS / EAGAIN on send (the interface's transmit queue is full) is counted and reported
///   as SendStatus::queue_full, never fatal.
/// - While bus-off, send() refuses (no command is queued to go out stale after recovery);
///   a controller restart error frame brings the state back to error-active.
///
/// send() and receive() allocate nothing and take no lock: real-time safe (receive with a
/// timeout blocks in the kernel only, as any CAN I/O does).
class SocketCanBus final : public CanBus {
 public:
  /// Opens and binds `interface`. Errors: not_supported ("AF_CAN not supported by this
  /// kernel") when the kernel lacks PF_CAN, not_found for an unknown interface, io_error else.
  static core::Result<std::unique_ptr<SocketCanBus>> open(const std::string& interface);
  ~SocketCanBus() override;
  SocketCanBus(const SocketCanBus&) = delete;
  SocketCanBus& operator=(const SocketCanBus&) = delete;

  SendStatus send(const CanFrame& frame) noexcept override;
  ReceiveStatus receive(CanFrame& out, core::Nanoseconds timeout) noexcept override;
  core::Status set_filters(std::span<const CanFilter> filters) override;
  BusState state() const noexcept override { return state_.load(std::memory_order_acquire); }
  CanBusStats stats() const noexcept override;
  std::string_view name() const noexcept override { return interface_; }
  int fd() const noexcept { return fd_; }

 private:
  SocketCanBus(int fd, std::string interface);
  void handle_error_frame(const CanFrame& frame) noexcept;

  int fd_;
  std::string interface_;
  std::atomic<BusState> state_{BusState::error_active};
  struct Counters {
    std::atomic<std::uint64_t> rx_frames{0}, tx_frames{0}, rx_dropped{0}, tx_dropped{0}, enobufs{0},
        error_frames{0}, bus_off_events{0}, io_errors{0};
  } counters_;
};

}  // namespace amr::hal
