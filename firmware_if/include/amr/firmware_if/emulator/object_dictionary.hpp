#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

namespace amr::firmware_if::emulator {

enum class Access : std::uint8_t { ro, rw, wo, constant };

/// One object dictionary entry. Values are held raw (little-endian semantics, up to 32 bits);
/// signed objects are stored two's-complement and interpreted by whoever reads them.
struct OdEntry {
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint8_t size = 0;  ///< bytes: 1, 2 or 4
  Access access = Access::rw;
  bool mappable = false;
  bool communication = false;  ///< 0x1000..0x1FFF: reset by NMT reset communication
  std::uint32_t value = 0;
  std::uint32_t default_value = 0;
};

/// The wheel module's object dictionary: a fixed table built once (no allocation afterwards).
class ObjectDictionary {
 public:
  static constexpr std::size_t kCapacity = 64;

  /// The module's objects with their defaults for `node_id` (COB-IDs of the predefined set).
  explicit ObjectDictionary(std::uint8_t node_id);

  OdEntry* find(std::uint16_t index, std::uint8_t sub) noexcept;
  const OdEntry* find(std::uint16_t index, std::uint8_t sub) const noexcept;
  /// True when an object with this index exists (any sub-index): tells "no object" from "no sub".
  bool has_index(std::uint16_t index) const noexcept;
  std::uint32_t get(std::uint16_t index, std::uint8_t sub) const noexcept;
  /// Sets without access checks (the firmware's own writes). Unknown objects are ignored.
  void set(std::uint16_t index, std::uint8_t sub, std::uint32_t value) noexcept;

  /// Restores the defaults: communication objects only, or everything.
  void reset(bool communication_only) noexcept;

 private:
  void add(std::uint16_t index, std::uint8_t sub, std::uint8_t size, Access access, bool mappable,
           std::uint32_t value) noexcept;
  std::array<OdEntry, kCapacity> entries_{};
  std::size_t count_ = 0;
};

}  // namespace amr::firmware_if::emulator
