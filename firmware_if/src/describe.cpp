#include "amr/firmware_if/describe.hpp"

#include <cstdio>

#include "amr/firmware_if/canopen.hpp"
#include "amr/firmware_if/cia402.hpp"

namespace amr::firmware_if {
namespace {

std::string fmt(const char* f, auto... args) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, args...);
  return buf;
}

std::uint32_t le(const hal::CanFrame& f, std::size_t at, std::size_t n) {
  std::uint32_t v = 0;
  for (std::size_t i = 0; i < n; ++i)
    v |= static_cast<std::uint32_t>(f.data[at + i]) << (8 * i);
  return v;
}

std::string_view command_name(std::uint16_t cw) {
  using cia402::Command;
  switch (cia402::decode_controlword(cw, (cw & 0x80) != 0)) {
    case Command::disable_voltage:
      return "disable voltage";
    case Command::quick_stop:
      return "quick stop";
    case Command::shutdown:
      return "shutdown";
    case Command::switch_on:
      return "switch on";
    case Command::enable_operation:
      return "enable operation";
    case Command::disable_operation:
      return "disable operation";
    case Command::fault_reset:
      return "fault reset";
    case Command::none:
      return "no command";
  }
  return "?";
}

std::string malformed(std::string_view what, std::uint8_t node, canopen::DecodeError e) {
  return fmt("%.*s node %u: malformed (%.*s)", static_cast<int>(what.size()), what.data(), node,
             static_cast<int>(canopen::to_string(e).size()), canopen::to_string(e).data());
}

}  // namespace

std::string to_candump(const hal::CanFrame& f) {
  std::string s = f.extended ? fmt("%08X#", f.id) : fmt("%03X#", f.id);
  if (f.rtr)
    return s + "R";
  for (std::size_t i = 0; i < f.dlc && i < 8; ++i)
    s += fmt("%02X", f.data[i]);
  return s;
}

std::string describe(const hal::CanFrame& f) {
  using namespace canopen;
  if (f.extended)
    return "extended frame (not CANopen)";
  const CobId c = classify(f.id);
  const unsigned n = c.node;
  switch (c.function) {
    case FunctionCode::nmt: {
      const auto m = decode_nmt(f);
      if (!m.ok())
        return malformed("NMT", 0, m.error);
      const auto name = to_string(m.value.command);
      return m.value.node == 0
                 ? fmt("NMT %.*s all nodes", static_cast<int>(name.size()), name.data())
                 : fmt("NMT %.*s node %u", static_cast<int>(name.size()), name.data(),
                       m.value.node);
    }
    case FunctionCode::sync:
      return decode_sync(f) == DecodeError::none ? std::string("SYNC")
                                                 : malformed("SYNC", 0, decode_sync(f));
    case FunctionCode::emcy: {
      const auto e = decode_emcy(f);
      if (!e.ok())
        return malformed("EMCY", c.node, e.error);
      const auto name = emcy_name(e.value.error_code);
      return fmt("EMCY node %u: 0x%04X %.*s, error register 0x%02X", n, e.value.error_code,
                 static_cast<int>(name.size()), name.data(), e.value.error_register);
    }
    case FunctionCode::heartbeat: {
      const auto h = decode_heartbeat(f);
      if (!h.ok())
        return malformed("heartbeat", c.node, h.error);
      const auto name = to_string(h.value.state);
      return fmt("heartbeat node %u: %.*s", n, static_cast<int>(name.size()), name.data());
    }
    case FunctionCode::sdo_rx:
    case FunctionCode::sdo_tx: {
      const bool req = c.function == FunctionCode::sdo_rx;
      const auto s = req ? decode_sdo_request(f) : decode_sdo_response(f);
      const char* dir = req ? "SDO request" : "SDO response";
      if (!s.ok())
        return malformed(dir, c.node, s.error);
      const auto& v = s.value;
      switch (v.kind) {
        case SdoKind::download:
          return req ? fmt("%s node %u: download 0x%04X:%02X = %u (%u bytes)", dir, n, v.index,
                           v.subindex, v.value, v.size)
                     : fmt("%s node %u: download 0x%04X:%02X done", dir, n, v.index, v.subindex);
        case SdoKind::upload:
          return req ? fmt("%s node %u: upload 0x%04X:%02X", dir, n, v.index, v.subindex)
                     : fmt("%s node %u: 0x%04X:%02X = %u (%u bytes)", dir, n, v.index, v.subindex,
                           v.value, v.size);
        case SdoKind::abort: {
          const auto name = sdo_abort_name(v.value);
          return fmt("%s node %u: abort 0x%04X:%02X code 0x%08X (%.*s)", dir, n, v.index,
                     v.subindex, v.value, static_cast<int>(name.size()), name.data());
        }
      }
      return dir;
    }
    case FunctionCode::rpdo1: {
      if (f.dlc != 6)
        return malformed("RPDO1", c.node, DecodeError::wrong_dlc);
      const auto cw = static_cast<std::uint16_t>(le(f, 0, 2));
      const auto name = command_name(cw);
      return fmt("RPDO1 node %u: controlword 0x%04X (%.*s), target velocity %d", n, cw,
                 static_cast<int>(name.size()), name.data(),
                 static_cast<std::int32_t>(le(f, 2, 4)));
    }
    case FunctionCode::tpdo1: {
      if (f.dlc != 6)
        return malformed("TPDO1", c.node, DecodeError::wrong_dlc);
      const auto sw = static_cast<std::uint16_t>(le(f, 0, 2));
      const auto name = cia402::to_string(cia402::decode_statusword(sw));
      return fmt("TPDO1 node %u: statusword 0x%04X (%.*s), position %d", n, sw,
                 static_cast<int>(name.size()), name.data(),
                 static_cast<std::int32_t>(le(f, 2, 4)));
    }
    case FunctionCode::tpdo2:
      if (f.dlc != 4)
        return malformed("TPDO2", c.node, DecodeError::wrong_dlc);
      return fmt("TPDO2 node %u: velocity actual %d", n, static_cast<std::int32_t>(le(f, 0, 4)));
    case FunctionCode::rpdo2:
    case FunctionCode::tpdo3:
    case FunctionCode::rpdo3:
    case FunctionCode::tpdo4:
    case FunctionCode::rpdo4: {
      const auto name = to_string(c.function);
      return fmt("%.*s node %u: %u bytes (not mapped by this driver)",
                 static_cast<int>(name.size()), name.data(), n, f.dlc);
    }
    case FunctionCode::unknown:
      break;
  }
  return fmt("COB-ID 0x%03X: not part of the wheel-module protocol", f.id);
}

}  // namespace amr::firmware_if
