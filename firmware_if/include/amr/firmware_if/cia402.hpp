#pragma once

#include <cstdint>
#include <string_view>

/// CiA 402 power state machine: statusword decoding and controlword commands, shared by the
/// master driver and the emulated firmware.
namespace amr::firmware_if::cia402 {

enum class State : std::uint8_t {
  not_ready_to_switch_on,
  switch_on_disabled,
  ready_to_switch_on,
  switched_on,
  operation_enabled,
  quick_stop_active,
  fault_reaction_active,
  fault,
};
std::string_view to_string(State s) noexcept;

// Objects.
inline constexpr std::uint16_t kControlword = 0x6040;
inline constexpr std::uint16_t kStatusword = 0x6041;
inline constexpr std::uint16_t kAbortConnectionOption = 0x6007;
inline constexpr std::uint16_t kErrorCode = 0x603F;
inline constexpr std::uint16_t kQuickStopOption = 0x605A;
inline constexpr std::uint16_t kModesOfOperation = 0x6060;
inline constexpr std::uint16_t kModesOfOperationDisplay = 0x6061;
inline constexpr std::uint16_t kPositionActual = 0x6064;
inline constexpr std::uint16_t kVelocityActual = 0x606C;
inline constexpr std::uint16_t kProfileAcceleration = 0x6083;
inline constexpr std::uint16_t kProfileDeceleration = 0x6084;
inline constexpr std::uint16_t kQuickStopDeceleration = 0x6085;
inline constexpr std::uint16_t kTargetVelocity = 0x60FF;
inline constexpr std::int8_t kModeProfileVelocity = 3;

// Controlword commands (bits 0..3 and 7).
inline constexpr std::uint16_t kCwDisableVoltage = 0x0000;
inline constexpr std::uint16_t kCwQuickStop = 0x0002;
inline constexpr std::uint16_t kCwShutdown = 0x0006;
inline constexpr std::uint16_t kCwSwitchOn = 0x0007;
inline constexpr std::uint16_t kCwEnableOperation = 0x000F;
inline constexpr std::uint16_t kCwFaultReset = 0x0080;

// Statusword bits.
inline constexpr std::uint16_t kSwReadyToSwitchOn = 1u << 0;
inline constexpr std::uint16_t kSwSwitchedOn = 1u << 1;
inline constexpr std::uint16_t kSwOperationEnabled = 1u << 2;
inline constexpr std::uint16_t kSwFault = 1u << 3;
inline constexpr std::uint16_t kSwVoltageEnabled = 1u << 4;
inline constexpr std::uint16_t kSwQuickStop = 1u << 5;  ///< 0 = quick stop active
inline constexpr std::uint16_t kSwSwitchOnDisabled = 1u << 6;
inline constexpr std::uint16_t kSwWarning = 1u << 7;
inline constexpr std::uint16_t kSwRemote = 1u << 9;
inline constexpr std::uint16_t kSwTargetReached = 1u << 10;
inline constexpr std::uint16_t kSwInternalLimit = 1u << 11;

/// The state a statusword reports (CiA 402 table: masks 0x4F / 0x6F).
State decode_statusword(std::uint16_t statusword) noexcept;
/// The state bits (0..6) of a statusword for `s`; callers add remote / target-reached bits.
std::uint16_t statusword_bits(State s) noexcept;

/// The device command a controlword encodes.
enum class Command : std::uint8_t {
  disable_voltage,
  quick_stop,
  shutdown,
  switch_on,
  enable_operation,
  disable_operation,
  fault_reset,
  none,
};
/// Decodes bits 0..3 (bit 7 edge detection is the caller's: pass `fault_reset_edge`).
Command decode_controlword(std::uint16_t controlword, bool fault_reset_edge) noexcept;

}  // namespace amr::firmware_if::cia402
