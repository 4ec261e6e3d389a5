#include "amr/firmware_if/cia402.hpp"

namespace amr::firmware_if::cia402 {

std::string_view to_string(State s) noexcept {
  switch (s) {
    case State::not_ready_to_switch_on:
      return "not ready to switch on";
    case State::switch_on_disabled:
      return "switch on disabled";
    case State::ready_to_switch_on:
      return "ready to switch on";
    case State::switched_on:
      return "switched on";
    case State::operation_enabled:
      return "operation enabled";
    case State::quick_stop_active:
      return "quick stop active";
    case State::fault_reaction_active:
      return "fault reaction active";
    case State::fault:
      return "fault";
  }
  return "unknown";
}

State decode_statusword(std::uint16_t sw) noexcept {
  if ((sw & 0x4F) == 0x00)
    return State::not_ready_to_switch_on;
  if ((sw & 0x4F) == 0x40)
    return State::switch_on_disabled;
  if ((sw & 0x6F) == 0x21)
    return State::ready_to_switch_on;
  if ((sw & 0x6F) == 0x23)
    return State::switched_on;
  if ((sw & 0x6F) == 0x27)
    return State::operation_enabled;
  if ((sw & 0x6F) == 0x07)
    return State::quick_stop_active;
  if ((sw & 0x4F) == 0x0F)
    return State::fault_reaction_active;
  if ((sw & 0x4F) == 0x08)
    return State::fault;
  return State::not_ready_to_switch_on;  // reserved patterns: treat as not ready
}

std::uint16_t statusword_bits(State s) noexcept {
  switch (s) {
    case State::not_ready_to_switch_on:
      return 0x0000;
    case State::switch_on_disabled:
      return 0x0040;
    case State::ready_to_switch_on:
      return 0x0021;
    case State::switched_on:
      return 0x0023;
    case State::operation_enabled:
      return 0x0027;
    case State::quick_stop_active:
      return 0x0007;
    case State::fault_reaction_active:
      return 0x000F;
    case State::fault:
      return 0x0008;
  }
  return 0;
}

Command decode_controlword(std::uint16_t cw, bool fault_reset_edge) noexcept {
  if (fault_reset_edge)
    return Command::fault_reset;
  if ((cw & 0x0002) == 0)
    return Command::disable_voltage;  // xxxx xx0x
  if ((cw & 0x0006) == 0x0002)
    return Command::quick_stop;  // xxxx x01x
  if ((cw & 0x0007) == 0x0006)
    return Command::shutdown;  // xxxx x110
  if ((cw & 0x000F) == 0x0007)
    return Command::switch_on;  // xxxx 0111 (also disable operation)
  if ((cw & 0x000F) == 0x000F)
    return Command::enable_operation;
  return Command::none;
}

}  // namespace amr::firmware_if::cia402
