#include "amr/firmware_if/emulator/object_dictionary.hpp"

#include "amr/firmware_if/canopen.hpp"
#include "amr/firmware_if/cia402.hpp"

namespace amr::firmware_if::emulator {

ObjectDictionary::ObjectDictionary(std::uint8_t node_id) {
  using namespace canopen;
  using namespace cia402;
  const std::uint32_t n = node_id;
  constexpr std::uint32_t kInvalid = 0x80000000u;
  add(0x1000, 0, 4, Access::constant, false, 0x00020192);  // device type: CiA 402 drive
  add(0x1001, 0, 1, Access::ro, false, 0);                 // error register
  add(0x1016, 0, 1, Access::constant, false, 1);           // consumer heartbeat: 1 entry
  add(0x1016, 1, 4, Access::rw, false, 0);                 // node << 16 | time [ms]
  add(0x1017, 0, 2, Access::rw, false, 0);                 // producer heartbeat [ms]
  add(0x1018, 0, 1, Access::constant, false, 1);
  add(0x1018, 1, 4, Access::constant, false, 0x00000A11);  // vendor id (emulated)
  // RPDO1 / RPDO2 communication (COB-ID, transmission type, event timer = deadline [ms]).
  add(0x1400, 1, 4, Access::rw, false, kRpdo1Base + n);
  add(0x1400, 2, 1, Access::rw, false, 0xFF);
  add(0x1400, 5, 2, Access::rw, false, 0);
  add(0x1401, 1, 4, Access::rw, false, kInvalid | (kRpdo2Base + n));
  add(0x1401, 2, 1, Access::rw, false, 0xFF);
  add(0x1401, 5, 2, Access::rw, false, 0);
  add(0x1600, 0, 1, Access::rw, false, 1);
  add(0x1600, 1, 4, Access::rw, false, mapping_entry(kControlword, 0, 16));
  add(0x1600, 2, 4, Access::rw, false, 0);
  add(0x1600, 3, 4, Access::rw, false, 0);
  add(0x1600, 4, 4, Access::rw, false, 0);
  add(0x1601, 0, 1, Access::rw, false, 0);
  add(0x1601, 1, 4, Access::rw, false, 0);
  add(0x1601, 2, 4, Access::rw, false, 0);
  // TPDO1 / TPDO2 communication and mapping.
  add(0x1800, 1, 4, Access::rw, false, kTpdo1Base + n);
  add(0x1800, 2, 1, Access::rw, false, 0xFF);
  add(0x1801, 1, 4, Access::rw, false, kInvalid | (kTpdo2Base + n));
  add(0x1801, 2, 1, Access::rw, false, 0xFF);
  add(0x1A00, 0, 1, Access::rw, false, 1);
  add(0x1A00, 1, 4, Access::rw, false, mapping_entry(kStatusword, 0, 16));
  add(0x1A00, 2, 4, Access::rw, false, 0);
  add(0x1A00, 3, 4, Access::rw, false, 0);
  add(0x1A00, 4, 4, Access::rw, false, 0);
  add(0x1A01, 0, 1, Access::rw, false, 0);
  add(0x1A01, 1, 4, Access::rw, false, 0);
  add(0x1A01, 2, 4, Access::rw, false, 0);
  // CiA 402 drive profile.
  add(kAbortConnectionOption, 0, 2, Access::rw, false, 1);
  add(kErrorCode, 0, 2, Access::ro, true, 0);
  add(kControlword, 0, 2, Access::rw, true, 0);
  add(kStatusword, 0, 2, Access::ro, true, 0);
  add(kQuickStopOption, 0, 2, Access::rw, false, 6);  // stop on quick-stop ramp, stay in QSA
  add(kModesOfOperation, 0, 1, Access::rw, true, 0);
  add(kModesOfOperationDisplay, 0, 1, Access::ro, true, 0);
  add(kPositionActual, 0, 4, Access::ro, true, 0);
  add(kVelocityActual, 0, 4, Access::ro, true, 0);
  add(kProfileAcceleration, 0, 4, Access::rw, true, 1000);
  add(kProfileDeceleration, 0, 4, Access::rw, true, 1000);
  add(kQuickStopDeceleration, 0, 4, Access::rw, true, 10000);
  add(kTargetVelocity, 0, 4, Access::rw, true, 0);
  add(0x6502, 0, 4, Access::constant, false, 1u << 2);  // supported drive modes: pv
}

void ObjectDictionary::add(std::uint16_t index, std::uint8_t sub, std::uint8_t size, Access access,
                           bool mappable, std::uint32_t value) noexcept {
  if (count_ >= entries_.size()) {
    return;  // table is sized for the objects above; a static_assert-like guard
  }
  const bool comm = index >= 0x1000 && index < 0x2000;
  entries_[count_++] = OdEntry{index, sub, size, access, mappable, comm, value, value};
}

OdEntry* ObjectDictionary::find(std::uint16_t index, std::uint8_t sub) noexcept {
  for (std::size_t i = 0; i < count_; ++i) {
    if (entries_[i].index == index && entries_[i].subindex == sub) {
      return &entries_[i];
    }
  }
  return nullptr;
}

const OdEntry* ObjectDictionary::find(std::uint16_t index, std::uint8_t sub) const noexcept {
  return const_cast<ObjectDictionary*>(this)->find(index, sub);
}

bool ObjectDictionary::has_index(std::uint16_t index) const noexcept {
  for (std::size_t i = 0; i < count_; ++i) {
    if (entries_[i].index == index) {
      return true;
    }
  }
  return false;
}

std::uint32_t ObjectDictionary::get(std::uint16_t index, std::uint8_t sub) const noexcept {
  const OdEntry* e = find(index, sub);
  return e != nullptr ? e->value : 0;
}

void ObjectDictionary::set(std::uint16_t index, std::uint8_t sub, std::uint32_t value) noexcept {
  if (OdEntry* e = find(index, sub)) {
    e->value = value;
  }
}

void ObjectDictionary::reset(bool communication_only) noexcept {
  for (std::size_t i = 0; i < count_; ++i) {
    if (!communication_only || entries_[i].communication) {
      entries_[i].value = entries_[i].default_value;
    }
  }
}

}  // namespace amr::firmware_if::emulator
