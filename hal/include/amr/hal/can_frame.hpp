#pragma once

#include <array>
#include <cstdint>

#include "amr/core/clock.hpp"

namespace amr::hal {

/// One classic CAN 2.0 frame (11-bit or 29-bit identifier, up to 8 data bytes).
struct CanFrame {
  std::uint32_t id = 0;  ///< 11-bit (0..0x7FF) unless `extended`
  std::uint8_t dlc = 0;  ///< data length code, 0..8
  bool extended = false;
  bool rtr = false;  ///< remote transmission request (no data)
  std::array<std::uint8_t, 8> data{};
  /// Receive time on the bus's clock (kernel SO_TIMESTAMP for SocketCAN, the hub's clock for
  /// VirtualCanBus). Ignored on send.
  core::Nanoseconds timestamp{0};
};

/// Convenience constructor: `make_frame(0x602, {0x2B, 0x17, 0x10, 0x00, 0x64, 0, 0, 0})`.
template <std::size_t N>
constexpr CanFrame make_frame(std::uint32_t id, const std::uint8_t (&bytes)[N]) noexcept {
  static_assert(N <= 8, "a classic CAN frame carries at most 8 bytes");
  CanFrame f;
  f.id = id;
  f.dlc = static_cast<std::uint8_t>(N);
  for (std::size_t i = 0; i < N; ++i) {
    f.data[i] = bytes[i];
  }
  return f;
}

constexpr CanFrame make_frame(std::uint32_t id) noexcept {
  CanFrame f;
  f.id = id;
  return f;
}

/// A kernel-style acceptance filter: a frame passes when (frame.id & mask) == (id & mask).
struct CanFilter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0;
};

}  // namespace amr::hal
