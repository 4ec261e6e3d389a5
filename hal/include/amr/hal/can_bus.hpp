#pragma once

#include <cstdint>
#include <span>
#include <string_view>

#include "amr/core/clock.hpp"
#include "amr/core/result.hpp"
#include "amr/hal/can_frame.hpp"

namespace amr::hal {

/// CAN controller state as reported by error frames (SocketCAN) or fault injection (virtual).
enum class BusState {
  error_active,   ///< normal operation
  error_warning,  ///< error counters above 96
  error_passive,  ///< error counters above 127: the node no longer sends active error flags
  bus_off,        ///< the controller left the bus; sending is impossible until it recovers
  down,           ///< the interface is not open / administratively down
};
std::string_view to_string(BusState state) noexcept;

/// Outcome of a non-blocking send.
enum class SendStatus {
  ok,          ///< queued for transmission
  queue_full,  ///< transmit queue full (ENOBUFS / EAGAIN): counted, try again next cycle
  bus_off,     ///< the controller is bus-off or the interface is down
  invalid,     ///< the frame itself is invalid (dlc > 8, id out of range)
  io_error,    ///< any other operating-system error (counted)
};
std::string_view to_string(SendStatus status) noexcept;

/// Outcome of a receive.
enum class ReceiveStatus {
  frame,     ///< `out` holds a frame
  timeout,   ///< nothing arrived before the timeout
  bus_off,   ///< the bus is off / down; nothing can arrive
  io_error,  ///< the operating system refused (counted)
};

/// Counters since open; monotonically increasing.
struct CanBusStats {
  std::uint64_t rx_frames = 0;   ///< frames handed to the caller
  std::uint64_t tx_frames = 0;   ///< frames accepted for transmission
  std::uint64_t rx_dropped = 0;  ///< frames lost before the caller saw them (overflow, SO_RXQ_OVFL)
  std::uint64_t tx_dropped = 0;  ///< frames refused or swallowed on send
  std::uint64_t enobufs = 0;     ///< sends refused with ENOBUFS / EAGAIN (queue full)
  std::uint64_t error_frames = 0;     ///< CAN error frames seen (SocketCAN) / injected errors
  std::uint64_t bus_off_events = 0;   ///< transitions into bus_off
  std::uint64_t injected_losses = 0;  ///< frames dropped by VirtualCanBus fault injection
  std::uint64_t io_errors = 0;        ///< other OS errors
};

/// One node's port on a CAN bus.
///
/// Threading: one thread sends and one thread receives on a given port (they may be the same
/// thread). send() and receive() with timeout 0 are real-time safe in the implementations
/// here: they allocate nothing and never wait on a lock.
class CanBus {
 public:
  virtual ~CanBus() = default;

  /// Non-blocking: queues the frame or says why not.
  virtual SendStatus send(const CanFrame& frame) noexcept = 0;

  /// Returns the next received frame in bus order, waiting at most `timeout` (0 = poll).
  virtual ReceiveStatus receive(CanFrame& out, core::Nanoseconds timeout) noexcept = 0;

  /// Acceptance filters; an empty list accepts everything. Not real-time safe (call at set-up).
  virtual core::Status set_filters(std::span<const CanFilter> filters) = 0;

  virtual BusState state() const noexcept = 0;
  virtual CanBusStats stats() const noexcept = 0;
  /// Interface name for messages ("vcan0", "virtual:2").
  virtual std::string_view name() const noexcept = 0;
};

/// True when `frame` passes `filters` (empty = accept all), with kernel semantics.
bool passes(std::span<const CanFilter> filters, const CanFrame& frame) noexcept;

}  // namespace amr::hal
