#include "amr/hal/can_bus.hpp"

namespace amr::hal {

std::string_view to_string(BusState state) noexcept {
  switch (state) {
    case BusState::error_active:
      return "error-active";
    case BusState::error_warning:
      return "error-warning";
    case BusState::error_passive:
      return "error-passive";
    case BusState::bus_off:
      return "bus-off";
    case BusState::down:
      return "down";
  }
  return "unknown";
}

std::string_view to_string(SendStatus status) noexcept {
  switch (status) {
    case SendStatus::ok:
      return "ok";
    case SendStatus::queue_full:
      return "transmit queue full";
    case SendStatus::bus_off:
      return "bus-off";
    case SendStatus::invalid:
      return "invalid frame";
    case SendStatus::io_error:
      return "I/O error";
  }
  return "unknown";
}

bool passes(std::span<const CanFilter> filters, const CanFrame& frame) noexcept {
  if (filters.empty()) {
    return true;
  }
  for (const CanFilter& f : filters) {
    if ((frame.id & f.mask) == (f.id & f.mask)) {
      return true;
    }
  }
  return false;
}

}  // namespace amr::hal
