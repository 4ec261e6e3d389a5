#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

#include "amr/hal/can_frame.hpp"

/// CiA 301 frame codecs: NMT, SYNC, heartbeat, EMCY, expedited SDO, PDO packing.
///
/// Pure functions on hal::CanFrame. Decoders validate everything (COB-ID, DLC, command
/// specifiers) and return a DecodeError for malformed input; none allocates or throws, so the
/// driver's real-time cycle and the emulator may call them on any frame from the wire.
namespace amr::firmware_if::canopen {

// Function codes (COB-ID base; add the node id 1..127).
inline constexpr std::uint32_t kNmtCobId = 0x000;
inline constexpr std::uint32_t kSyncCobId = 0x080;
inline constexpr std::uint32_t kEmcyBase = 0x080;
inline constexpr std::uint32_t kTpdo1Base = 0x180;
inline constexpr std::uint32_t kRpdo1Base = 0x200;
inline constexpr std::uint32_t kTpdo2Base = 0x280;
inline constexpr std::uint32_t kRpdo2Base = 0x300;
inline constexpr std::uint32_t kTpdo3Base = 0x380;
inline constexpr std::uint32_t kRpdo3Base = 0x400;
inline constexpr std::uint32_t kTpdo4Base = 0x480;
inline constexpr std::uint32_t kRpdo4Base = 0x500;
inline constexpr std::uint32_t kSdoTxBase = 0x580;  ///< server (module) -> client (master)
inline constexpr std::uint32_t kSdoRxBase = 0x600;  ///< client (master) -> server (module)
inline constexpr std::uint32_t kHeartbeatBase = 0x700;

enum class DecodeError {
  none,
  wrong_cob_id,  ///< the frame is not of the expected kind
  wrong_dlc,     ///< data length does not match the message
  remote_frame,  ///< RTR frames carry no CANopen payload here
  bad_command,   ///< unknown NMT command / SDO command specifier
  bad_node_id,   ///< node id outside 0..127 (0 only where broadcast is allowed)
  unsupported,   ///< valid CANopen we do not implement (segmented / block SDO)
  bad_mapping,   ///< PDO mapping not byte aligned or longer than 64 bits
};
std::string_view to_string(DecodeError e) noexcept;

/// Value-or-error without allocation (core::Result carries a string).
template <class T>
struct Decoded {
  T value{};
  DecodeError error = DecodeError::none;
  bool ok() const noexcept { return error == DecodeError::none; }
};

/// What a COB-ID means under the predefined connection set.
enum class FunctionCode {
  nmt,
  sync,
  emcy,
  tpdo1,
  rpdo1,
  tpdo2,
  rpdo2,
  tpdo3,
  rpdo3,
  tpdo4,
  rpdo4,
  sdo_tx,
  sdo_rx,
  heartbeat,
  unknown,
};
struct CobId {
  FunctionCode function = FunctionCode::unknown;
  std::uint8_t node = 0;
};
CobId classify(std::uint32_t cob_id) noexcept;
std::string_view to_string(FunctionCode f) noexcept;

// --- NMT ---------------------------------------------------------------------------------
enum class NmtCommand : std::uint8_t {
  start = 0x01,
  stop = 0x02,
  enter_pre_operational = 0x80,
  reset_node = 0x81,
  reset_communication = 0x82,
};
std::string_view to_string(NmtCommand c) noexcept;
struct NmtMessage {
  NmtCommand command = NmtCommand::start;
  std::uint8_t node = 0;  ///< 0 = all nodes
};
hal::CanFrame encode_nmt(NmtCommand command, std::uint8_t node) noexcept;
Decoded<NmtMessage> decode_nmt(const hal::CanFrame& f) noexcept;

// --- SYNC --------------------------------------------------------------------------------
hal::CanFrame encode_sync() noexcept;
/// Accepts DLC 0 or 1 (with the optional SYNC counter).
DecodeError decode_sync(const hal::CanFrame& f) noexcept;

// --- Heartbeat / NMT state -----------------------------------------------------------------
enum class NmtState : std::uint8_t {
  boot_up = 0x00,
  stopped = 0x04,
  operational = 0x05,
  pre_operational = 0x7F,
};
std::string_view to_string(NmtState s) noexcept;
struct Heartbeat {
  std::uint8_t node = 0;
  NmtState state = NmtState::boot_up;
};
hal::CanFrame encode_heartbeat(std::uint8_t node, NmtState state) noexcept;
Decoded<Heartbeat> decode_heartbeat(const hal::CanFrame& f) noexcept;

// --- EMCY ----------------------------------------------------------------------------------
struct Emcy {
  std::uint8_t node = 0;
  std::uint16_t error_code = 0;     ///< CiA 301 / 402 error code (0x0000 = error reset)
  std::uint8_t error_register = 0;  ///< 0x1001
  std::array<std::uint8_t, 5> vendor{};
};
hal::CanFrame encode_emcy(const Emcy& e) noexcept;
Decoded<Emcy> decode_emcy(const hal::CanFrame& f) noexcept;
/// Human name of an EMCY error code ("continuous over-current"); "unknown" for others.
std::string_view emcy_name(std::uint16_t error_code) noexcept;

// --- SDO (expedited) -----------------------------------------------------------------------
enum class SdoKind : std::uint8_t { download, upload, abort };
/// A client request (0x600+n) or a server response (0x580+n).
struct Sdo {
  std::uint8_t node = 0;
  SdoKind kind = SdoKind::download;
  std::uint16_t index = 0;
  std::uint8_t subindex = 0;
  std::uint32_t value = 0;  ///< data (download request / upload response) or abort code
  std::uint8_t size = 0;    ///< data bytes 1..4 where indicated, 0 otherwise
};
/// Download request, e.g. 0x1017:00 = 100 as 2 bytes -> 602#2B17106400000000.
hal::CanFrame encode_sdo_download(std::uint8_t node, std::uint16_t index, std::uint8_t sub,
                                  std::uint32_t value, std::uint8_t size) noexcept;
hal::CanFrame encode_sdo_upload_request(std::uint8_t node, std::uint16_t index,
                                        std::uint8_t sub) noexcept;
hal::CanFrame encode_sdo_download_response(std::uint8_t node, std::uint16_t index,
                                           std::uint8_t sub) noexcept;
hal::CanFrame encode_sdo_upload_response(std::uint8_t node, std::uint16_t index, std::uint8_t sub,
                                         std::uint32_t value, std::uint8_t size) noexcept;
/// `from_server` selects the COB-ID: 0x580+n (true) or 0x600+n.
hal::CanFrame encode_sdo_abort(std::uint8_t node, std::uint16_t index, std::uint8_t sub,
                               std::uint32_t code, bool from_server) noexcept;
/// Requests on 0x600+n: expedited download, upload initiate, abort.
Decoded<Sdo> decode_sdo_request(const hal::CanFrame& f) noexcept;
/// Responses on 0x580+n: download ack, expedited upload response, abort.
Decoded<Sdo> decode_sdo_response(const hal::CanFrame& f) noexcept;

namespace sdo_abort {
inline constexpr std::uint32_t kTimeout = 0x05040000;
inline constexpr std::uint32_t kBadCommand = 0x05040001;
inline constexpr std::uint32_t kUnsupportedAccess = 0x06010000;
inline constexpr std::uint32_t kWriteOnly = 0x06010001;
inline constexpr std::uint32_t kReadOnly = 0x06010002;
inline constexpr std::uint32_t kNoObject = 0x06020000;
inline constexpr std::uint32_t kNotMappable = 0x06040041;
inline constexpr std::uint32_t kPdoTooLong = 0x06040042;
inline constexpr std::uint32_t kLengthMismatch = 0x06070010;
inline constexpr std::uint32_t kNoSubindex = 0x06090011;
inline constexpr std::uint32_t kValueRange = 0x06090030;
inline constexpr std::uint32_t kGeneral = 0x08000000;
inline constexpr std::uint32_t kDeviceState = 0x08000022;
}  // namespace sdo_abort
std::string_view sdo_abort_name(std::uint32_t code) noexcept;

// --- PDO -----------------------------------------------------------------------------------
/// A mapping entry as written to 0x16xx / 0x1Axx: index << 16 | subindex << 8 | bit length.
constexpr std::uint32_t mapping_entry(std::uint16_t index, std::uint8_t sub,
                                      std::uint8_t bits) noexcept {
  return (static_cast<std::uint32_t>(index) << 16) | (static_cast<std::uint32_t>(sub) << 8) | bits;
}
struct PdoMapping {
  std::array<std::uint32_t, 8> entries{};
  std::uint8_t count = 0;
  /// Total bits, or DecodeError::bad_mapping when not byte aligned / > 64 bits.
  Decoded<std::uint8_t> total_bits() const noexcept;
};
/// Packs raw values (little endian, truncated to each entry's length) into `out`'s data and
/// sets its DLC. `values.size()` must equal `mapping.count`.
DecodeError pack_pdo(const PdoMapping& mapping, std::span<const std::uint32_t> values,
                     hal::CanFrame& out) noexcept;
/// Unpacks a PDO's data into `values` (zero-extended). The DLC must match the mapping.
DecodeError unpack_pdo(const PdoMapping& mapping, const hal::CanFrame& f,
                       std::span<std::uint32_t> values) noexcept;

}  // namespace amr::firmware_if::canopen
