#include "amr/firmware_if/canopen.hpp"

namespace amr::firmware_if::canopen {
namespace {

std::uint32_t le32(const hal::CanFrame& f, std::size_t at) noexcept {
  return static_cast<std::uint32_t>(f.data[at]) |
         (static_cast<std::uint32_t>(f.data[at + 1]) << 8) |
         (static_cast<std::uint32_t>(f.data[at + 2]) << 16) |
         (static_cast<std::uint32_t>(f.data[at + 3]) << 24);
}

void put_le32(hal::CanFrame& f, std::size_t at, std::uint32_t v) noexcept {
  for (std::size_t i = 0; i < 4; ++i) {
    f.data[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
  }
}

hal::CanFrame sdo_frame(std::uint32_t cob, std::uint8_t cmd, std::uint16_t index, std::uint8_t sub,
                        std::uint32_t value) noexcept {
  hal::CanFrame f;
  f.id = cob;
  f.dlc = 8;
  f.data[0] = cmd;
  f.data[1] = static_cast<std::uint8_t>(index);
  f.data[2] = static_cast<std::uint8_t>(index >> 8);
  f.data[3] = sub;
  put_le32(f, 4, value);
  return f;
}

std::uint32_t truncate(std::uint32_t value, std::uint8_t size) noexcept {
  return size >= 4 ? value : value & ((1u << (8 * size)) - 1u);
}

}  // namespace

std::string_view to_string(DecodeError e) noexcept {
  switch (e) {
    case DecodeError::none:
      return "ok";
    case DecodeError::wrong_cob_id:
      return "wrong COB-ID for this message";
    case DecodeError::wrong_dlc:
      return "wrong data length";
    case DecodeError::remote_frame:
      return "remote frame";
    case DecodeError::bad_command:
      return "unknown command specifier";
    case DecodeError::bad_node_id:
      return "node id outside 1..127";
    case DecodeError::unsupported:
      return "unsupported transfer (segmented / block SDO)";
    case DecodeError::bad_mapping:
      return "PDO mapping not byte aligned or longer than 64 bits";
  }
  return "unknown";
}

CobId classify(std::uint32_t cob_id) noexcept {
  if (cob_id == kNmtCobId) {
    return {FunctionCode::nmt, 0};
  }
  if (cob_id == kSyncCobId) {
    return {FunctionCode::sync, 0};
  }
  if (cob_id > 0x7FF) {
    return {};
  }
  const auto node = static_cast<std::uint8_t>(cob_id & 0x7F);
  if (node == 0) {
    return {};
  }
  switch (cob_id & 0x780) {
    case kEmcyBase:
      return {FunctionCode::emcy, node};
    case kTpdo1Base:
      return {FunctionCode::tpdo1, node};
    case kRpdo1Base:
      return {FunctionCode::rpdo1, node};
    case kTpdo2Base:
      return {FunctionCode::tpdo2, node};
    case kRpdo2Base:
      return {FunctionCode::rpdo2, node};
    case kTpdo3Base:
      return {FunctionCode::tpdo3, node};
    case kRpdo3Base:
      return {FunctionCode::rpdo3, node};
    case kTpdo4Base:
      return {FunctionCode::tpdo4, node};
    case kRpdo4Base:
      return {FunctionCode::rpdo4, node};
    case kSdoTxBase:
      return {FunctionCode::sdo_tx, node};
    case kSdoRxBase:
      return {FunctionCode::sdo_rx, node};
    case kHeartbeatBase:
      return {FunctionCode::heartbeat, node};
    default:
      return {};
  }
}

std::string_view to_string(FunctionCode f) noexcept {
  switch (f) {
    case FunctionCode::nmt:
      return "NMT";
    case FunctionCode::sync:
      return "SYNC";
    case FunctionCode::emcy:
      return "EMCY";
    case FunctionCode::tpdo1:
      return "TPDO1";
    case FunctionCode::rpdo1:
      return "RPDO1";
    case FunctionCode::tpdo2:
      return "TPDO2";
    case FunctionCode::rpdo2:
      return "RPDO2";
    case FunctionCode::tpdo3:
      return "TPDO3";
    case FunctionCode::rpdo3:
      return "RPDO3";
    case FunctionCode::tpdo4:
      return "TPDO4";
    case FunctionCode::rpdo4:
      return "RPDO4";
    case FunctionCode::sdo_tx:
      return "SDO response";
    case FunctionCode::sdo_rx:
      return "SDO request";
    case FunctionCode::heartbeat:
      return "heartbeat";
    case FunctionCode::unknown:
      return "unknown";
  }
  return "unknown";
}

std::string_view to_string(NmtCommand c) noexcept {
  switch (c) {
    case NmtCommand::start:
      return "start";
    case NmtCommand::stop:
      return "stop";
    case NmtCommand::enter_pre_operational:
      return "enter pre-operational";
    case NmtCommand::reset_node:
      return "reset node";
    case NmtCommand::reset_communication:
      return "reset communication";
  }
  return "unknown";
}

hal::CanFrame encode_nmt(NmtCommand command, std::uint8_t node) noexcept {
  return hal::make_frame(kNmtCobId, {static_cast<std::uint8_t>(command), node});
}

Decoded<NmtMessage> decode_nmt(const hal::CanFrame& f) noexcept {
  if (f.id != kNmtCobId || f.extended)
    return {{}, DecodeError::wrong_cob_id};
  if (f.rtr)
    return {{}, DecodeError::remote_frame};
  if (f.dlc != 2)
    return {{}, DecodeError::wrong_dlc};
  switch (f.data[0]) {
    case 0x01:
    case 0x02:
    case 0x80:
    case 0x81:
    case 0x82:
      break;
    default:
      return {{}, DecodeError::bad_command};
  }
  if (f.data[1] > 127)
    return {{}, DecodeError::bad_node_id};
  return {NmtMessage{static_cast<NmtCommand>(f.data[0]), f.data[1]}, DecodeError::none};
}

hal::CanFrame encode_sync() noexcept {
  return hal::make_frame(kSyncCobId);
}

DecodeError decode_sync(const hal::CanFrame& f) noexcept {
  if (f.id != kSyncCobId || f.extended)
    return DecodeError::wrong_cob_id;
  if (f.rtr)
    return DecodeError::remote_frame;
  if (f.dlc > 1)
    return DecodeError::wrong_dlc;
  return DecodeError::none;
}

std::string_view to_string(NmtState s) noexcept {
  switch (s) {
    case NmtState::boot_up:
      return "boot-up";
    case NmtState::stopped:
      return "stopped";
    case NmtState::operational:
      return "operational";
    case NmtState::pre_operational:
      return "pre-operational";
  }
  return "unknown";
}

hal::CanFrame encode_heartbeat(std::uint8_t node, NmtState state) noexcept {
  return hal::make_frame(kHeartbeatBase + node, {static_cast<std::uint8_t>(state)});
}

Decoded<Heartbeat> decode_heartbeat(const hal::CanFrame& f) noexcept {
  const CobId c = classify(f.id);
  if (f.extended || c.function != FunctionCode::heartbeat)
    return {{}, DecodeError::wrong_cob_id};
  if (f.rtr)
    return {{}, DecodeError::remote_frame};
  if (f.dlc != 1)
    return {{}, DecodeError::wrong_dlc};
  const std::uint8_t s = f.data[0] & 0x7F;  // bit 7 is the node-guarding toggle
  switch (s) {
    case 0x00:
    case 0x04:
    case 0x05:
    case 0x7F:
      break;
    default:
      return {{}, DecodeError::bad_command};
  }
  return {Heartbeat{c.node, static_cast<NmtState>(s)}, DecodeError::none};
}

hal::CanFrame encode_emcy(const Emcy& e) noexcept {
  hal::CanFrame f;
  f.id = kEmcyBase + e.node;
  f.dlc = 8;
  f.data[0] = static_cast<std::uint8_t>(e.error_code);
  f.data[1] = static_cast<std::uint8_t>(e.error_code >> 8);
  f.data[2] = e.error_register;
  for (std::size_t i = 0; i < 5; ++i)
    f.data[3 + i] = e.vendor[i];
  return f;
}

Decoded<Emcy> decode_emcy(const hal::CanFrame& f) noexcept {
  const CobId c = classify(f.id);
  if (f.extended || c.function != FunctionCode::emcy)
    return {{}, DecodeError::wrong_cob_id};
  if (f.rtr)
    return {{}, DecodeError::remote_frame};
  if (f.dlc != 8)
    return {{}, DecodeError::wrong_dlc};
  Emcy e;
  e.node = c.node;
  e.error_code = static_cast<std::uint16_t>(f.data[0] | (f.data[1] << 8));
  e.error_register = f.data[2];
  for (std::size_t i = 0; i < 5; ++i)
    e.vendor[i] = f.data[3 + i];
  return {e, DecodeError::none};
}

std::string_view emcy_name(std::uint16_t code) noexcept {
  switch (code) {
    case 0x0000:
      return "error reset / no error";
    case 0x1000:
      return "generic error";
    case 0x2310:
      return "continuous over-current";
    case 0x2320:
      return "short circuit";
    case 0x3210:
      return "DC link over-voltage";
    case 0x3220:
      return "DC link under-voltage";
    case 0x4310:
      return "drive over-temperature";
    case 0x5530:
      return "EEPROM fault";
    case 0x7305:
      return "incremental encoder 1 fault";
    case 0x8110:
      return "CAN overrun";
    case 0x8120:
      return "CAN error passive";
    case 0x8130:
      return "heartbeat / life guard error";
    case 0x8140:
      return "recovered from bus-off";
    case 0x8250:
      return "RPDO timeout";
    case 0x8611:
      return "following error";
    default:
      return "unknown";
  }
}

hal::CanFrame encode_sdo_download(std::uint8_t node, std::uint16_t index, std::uint8_t sub,
                                  std::uint32_t value, std::uint8_t size) noexcept {
  const std::uint8_t n = size >= 1 && size <= 4 ? size : 4;
  const auto cmd = static_cast<std::uint8_t>(0x23 | ((4 - n) << 2));
  return sdo_frame(kSdoRxBase + node, cmd, index, sub, truncate(value, n));
}

hal::CanFrame encode_sdo_upload_request(std::uint8_t node, std::uint16_t index,
                                        std::uint8_t sub) noexcept {
  return sdo_frame(kSdoRxBase + node, 0x40, index, sub, 0);
}

hal::CanFrame encode_sdo_download_response(std::uint8_t node, std::uint16_t index,
                                           std::uint8_t sub) noexcept {
  return sdo_frame(kSdoTxBase + node, 0x60, index, sub, 0);
}

hal::CanFrame encode_sdo_upload_response(std::uint8_t node, std::uint16_t index, std::uint8_t sub,
                                         std::uint32_t value, std::uint8_t size) noexcept {
  const std::uint8_t n = size >= 1 && size <= 4 ? size : 4;
  const auto cmd = static_cast<std::uint8_t>(0x43 | ((4 - n) << 2));
  return sdo_frame(kSdoTxBase + node, cmd, index, sub, truncate(value, n));
}

hal::CanFrame encode_sdo_abort(std::uint8_t node, std::uint16_t index, std::uint8_t sub,
                               std::uint32_t code, bool from_server) noexcept {
  return sdo_frame((from_server ? kSdoTxBase : kSdoRxBase) + node, 0x80, index, sub, code);
}

namespace {

Decoded<Sdo> decode_sdo_common(const hal::CanFrame& f, FunctionCode expected) noexcept {
  const CobId c = classify(f.id);
  if (f.extended || c.function != expected)
    return {{}, DecodeError::wrong_cob_id};
  if (f.rtr)
    return {{}, DecodeError::remote_frame};
  if (f.dlc != 8)
    return {{}, DecodeError::wrong_dlc};
  Sdo s;
  s.node = c.node;
  s.index = static_cast<std::uint16_t>(f.data[1] | (f.data[2] << 8));
  s.subindex = f.data[3];
  s.value = le32(f, 4);
  return {s, DecodeError::none};
}

// Expedited size from command bits: e = bit 1, s = bit 0, n = bits 2..3.
std::uint8_t expedited_size(std::uint8_t cmd) noexcept {
  return (cmd & 0x01) != 0 ? static_cast<std::uint8_t>(4 - ((cmd >> 2) & 0x03)) : 4;
}

}  // namespace

Decoded<Sdo> decode_sdo_request(const hal::CanFrame& f) noexcept {
  Decoded<Sdo> d = decode_sdo_common(f, FunctionCode::sdo_rx);
  if (!d.ok())
    return d;
  const std::uint8_t cmd = f.data[0];
  switch (cmd >> 5) {
    case 1:  // initiate download
      if ((cmd & 0x02) == 0)
        return {d.value, DecodeError::unsupported};  // segmented
      if ((cmd & 0x10) != 0)
        return {d.value, DecodeError::bad_command};  // reserved bit
      d.value.kind = SdoKind::download;
      d.value.size = expedited_size(cmd);
      d.value.value = truncate(d.value.value, d.value.size);
      return d;
    case 2:  // initiate upload
      if ((cmd & 0x1F) != 0)
        return {d.value, DecodeError::bad_command};
      d.value.kind = SdoKind::upload;
      d.value.value = 0;
      return d;
    case 4:
      if (cmd != 0x80)
        return {d.value, DecodeError::bad_command};
      d.value.kind = SdoKind::abort;
      return d;
    case 0:
    case 3:
    case 5:
    case 6:
      return {d.value, DecodeError::unsupported};  // segments, block transfers
    default:
      return {d.value, DecodeError::bad_command};
  }
}

Decoded<Sdo> decode_sdo_response(const hal::CanFrame& f) noexcept {
  Decoded<Sdo> d = decode_sdo_common(f, FunctionCode::sdo_tx);
  if (!d.ok())
    return d;
  const std::uint8_t cmd = f.data[0];
  switch (cmd >> 5) {
    case 3:  // initiate download response
      if ((cmd & 0x1F) != 0)
        return {d.value, DecodeError::bad_command};
      d.value.kind = SdoKind::download;
      d.value.value = 0;
      return d;
    case 2:  // initiate upload response
      if ((cmd & 0x02) == 0)
        return {d.value, DecodeError::unsupported};  // segmented
      if ((cmd & 0x10) != 0)
        return {d.value, DecodeError::bad_command};
      d.value.kind = SdoKind::upload;
      d.value.size = expedited_size(cmd);
      d.value.value = truncate(d.value.value, d.value.size);
      return d;
    case 4:
      if (cmd != 0x80)
        return {d.value, DecodeError::bad_command};
      d.value.kind = SdoKind::abort;
      return d;
    case 0:
    case 1:
    case 5:
    case 6:
      return {d.value, DecodeError::unsupported};
    default:
      return {d.value, DecodeError::bad_command};
  }
}

std::string_view sdo_abort_name(std::uint32_t code) noexcept {
  switch (code) {
    case sdo_abort::kTimeout:
      return "SDO protocol timed out";
    case sdo_abort::kBadCommand:
      return "command specifier not valid";
    case sdo_abort::kUnsupportedAccess:
      return "unsupported access to an object";
    case sdo_abort::kWriteOnly:
      return "attempt to read a write-only object";
    case sdo_abort::kReadOnly:
      return "attempt to write a read-only object";
    case sdo_abort::kNoObject:
      return "object does not exist";
    case sdo_abort::kNotMappable:
      return "object cannot be mapped to the PDO";
    case sdo_abort::kPdoTooLong:
      return "mapped objects exceed the PDO length";
    case sdo_abort::kLengthMismatch:
      return "data type length does not match";
    case sdo_abort::kNoSubindex:
      return "sub-index does not exist";
    case sdo_abort::kValueRange:
      return "value range of parameter exceeded";
    case sdo_abort::kGeneral:
      return "general error";
    case sdo_abort::kDeviceState:
      return "not possible in the present device state";
    default:
      return "unknown abort code";
  }
}

Decoded<std::uint8_t> PdoMapping::total_bits() const noexcept {
  if (count > entries.size())
    return {0, DecodeError::bad_mapping};
  unsigned bits = 0;
  for (std::size_t i = 0; i < count; ++i) {
    const unsigned len = entries[i] & 0xFF;
    if (len == 0 || len % 8 != 0 || len > 32)
      return {0, DecodeError::bad_mapping};
    bits += len;
  }
  if (bits > 64)
    return {0, DecodeError::bad_mapping};
  return {static_cast<std::uint8_t>(bits), DecodeError::none};
}

DecodeError pack_pdo(const PdoMapping& mapping, std::span<const std::uint32_t> values,
                     hal::CanFrame& out) noexcept {
  const auto bits = mapping.total_bits();
  if (!bits.ok() || values.size() != mapping.count)
    return DecodeError::bad_mapping;
  std::size_t at = 0;
  out.data.fill(0);
  for (std::size_t i = 0; i < mapping.count; ++i) {
    const std::size_t bytes = (mapping.entries[i] & 0xFF) / 8;
    for (std::size_t b = 0; b < bytes; ++b) {
      out.data[at++] = static_cast<std::uint8_t>(values[i] >> (8 * b));
    }
  }
  out.dlc = static_cast<std::uint8_t>(at);
  out.rtr = false;
  return DecodeError::none;
}

DecodeError unpack_pdo(const PdoMapping& mapping, const hal::CanFrame& f,
                       std::span<std::uint32_t> values) noexcept {
  const auto bits = mapping.total_bits();
  if (!bits.ok() || values.size() != mapping.count)
    return DecodeError::bad_mapping;
  if (f.rtr)
    return DecodeError::remote_frame;
  if (f.dlc != bits.value / 8)
    return DecodeError::wrong_dlc;
  std::size_t at = 0;
  for (std::size_t i = 0; i < mapping.count; ++i) {
    const std::size_t bytes = (mapping.entries[i] & 0xFF) / 8;
    std::uint32_t v = 0;
    for (std::size_t b = 0; b < bytes; ++b) {
      v |= static_cast<std::uint32_t>(f.data[at++]) << (8 * b);
    }
    values[i] = v;
  }
  return DecodeError::none;
}

}  // namespace amr::firmware_if::canopen
