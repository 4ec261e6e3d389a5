#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "amr/firmware_if/canopen.hpp"
#include "amr/firmware_if/cia402.hpp"

namespace amr::firmware_if::canopen {
namespace {

// candump notation "602#2B17106400000000" -> frame, for hand-checked tables.
hal::CanFrame parse(const std::string& text) {
  hal::CanFrame f;
  const auto hash = text.find('#');
  f.id = static_cast<std::uint32_t>(std::stoul(text.substr(0, hash), nullptr, 16));
  const std::string hex = text.substr(hash + 1);
  f.dlc = static_cast<std::uint8_t>(hex.size() / 2);
  for (std::size_t i = 0; i < f.dlc; ++i) {
    f.data[i] = static_cast<std::uint8_t>(std::stoul(hex.substr(2 * i, 2), nullptr, 16));
  }
  return f;
}

std::string print(const hal::CanFrame& f) {
  char buf[40];
  int n = std::snprintf(buf, sizeof buf, "%03X#", f.id);
  for (std::size_t i = 0; i < f.dlc; ++i) {
    n += std::snprintf(buf + n, sizeof buf - static_cast<std::size_t>(n), "%02X", f.data[i]);
  }
  return buf;
}

struct EncodeCase {
  const char* what;
  hal::CanFrame frame;
  const char* expected;
};

TEST(CanopenCodec, EncodersMatchHandCheckedFrames) {
  const EncodeCase cases[] = {
      // Byte 3 is the sub-index, data starts at byte 4 (CiA 301 7.2.4.3.3). The issue text's
      // "602#2B17106400000000" would be sub-index 0x64 with value 0; see the test below.
      {"SDO download 0x1017:00 = 100 ms (u16)", encode_sdo_download(2, 0x1017, 0, 100, 2),
       "602#2B17100064000000"},
      {"SDO download 0x6060:00 = 3 (i8)", encode_sdo_download(1, 0x6060, 0, 3, 1),
       "601#2F60600003000000"},
      {"SDO download 0x1016:01 = 0x007F012C (u32)",
       encode_sdo_download(1, 0x1016, 1, 0x007F012C, 4), "601#231610012C017F00"},
      {"SDO download 3 bytes", encode_sdo_download(5, 0x2000, 7, 0x123456, 3),
       "605#2700200756341200"},
      {"SDO upload request 0x6041:00", encode_sdo_upload_request(1, 0x6041, 0),
       "601#4041600000000000"},
      {"SDO download response", encode_sdo_download_response(2, 0x1017, 0), "582#6017100000000000"},
      {"SDO upload response u16 0x0237", encode_sdo_upload_response(1, 0x6041, 0, 0x0237, 2),
       "581#4B41600037020000"},
      {"SDO abort: object does not exist",
       encode_sdo_abort(1, 0x2000, 0, sdo_abort::kNoObject, true), "581#8000200000000206"},
      {"NMT start node 1", encode_nmt(NmtCommand::start, 1), "000#0101"},
      {"NMT reset communication all", encode_nmt(NmtCommand::reset_communication, 0), "000#8200"},
      {"SYNC", encode_sync(), "080#"},
      {"heartbeat node 2 operational", encode_heartbeat(2, NmtState::operational), "702#05"},
      {"boot-up node 1", encode_heartbeat(1, NmtState::boot_up), "701#00"},
      {"EMCY over-current node 1", encode_emcy(Emcy{1, 0x2310, 0x03, {}}), "081#1023030000000000"},
  };
  for (const auto& c : cases) {
    EXPECT_EQ(print(c.frame), c.expected) << c.what;
  }
}

TEST(CanopenCodec, Sdo1016FrameIsWhatTheSpecSays) {
  // 0x1016:01 = consumer node 0x7F, 300 ms = 0x007F012C -> bytes 2C 01 7F 00.
  EXPECT_EQ(print(encode_sdo_download(1, 0x1016, 1, 0x007F012C, 4)), "601#231610012C017F00");
}

TEST(CanopenCodec, DecodesSdoRequests) {
  struct Case {
    const char* frame;
    SdoKind kind;
    std::uint16_t index;
    std::uint8_t sub;
    std::uint32_t value;
    std::uint8_t size;
  };
  const Case cases[] = {
      {"602#2B17100064000000", SdoKind::download, 0x1017, 0, 100, 2},
      {"602#2B17106400000000", SdoKind::download, 0x1017, 0x64, 0, 2},  // the issue's example
      {"601#2F60600003FFFFFF", SdoKind::download, 0x6060, 0, 3, 1},     // bytes beyond size ignored
      {"601#231610012C017F00", SdoKind::download, 0x1016, 1, 0x007F012C, 4},
      {"601#2216100178563412", SdoKind::download, 0x1016, 1, 0x12345678, 4},  // size not indicated
      {"601#4041600000000000", SdoKind::upload, 0x6041, 0, 0, 0},
      {"601#8000200000000206", SdoKind::abort, 0x2000, 0, 0x06020000, 0},
  };
  for (const auto& c : cases) {
    const auto d = decode_sdo_request(parse(c.frame));
    ASSERT_TRUE(d.ok()) << c.frame << ": " << to_string(d.error);
    EXPECT_EQ(d.value.kind, c.kind) << c.frame;
    EXPECT_EQ(d.value.index, c.index) << c.frame;
    EXPECT_EQ(d.value.subindex, c.sub) << c.frame;
    EXPECT_EQ(d.value.value, c.value) << c.frame;
    EXPECT_EQ(d.value.size, c.size) << c.frame;
    EXPECT_EQ(d.value.node, parse(c.frame).id - 0x600) << c.frame;
  }
}

TEST(CanopenCodec, DecodesSdoResponses) {
  auto ack = decode_sdo_response(parse("582#6017100000000000"));
  ASSERT_TRUE(ack.ok());
  EXPECT_EQ(ack.value.kind, SdoKind::download);
  EXPECT_EQ(ack.value.index, 0x1017);
  auto up = decode_sdo_response(parse("581#4B41600037020000"));
  ASSERT_TRUE(up.ok());
  EXPECT_EQ(up.value.kind, SdoKind::upload);
  EXPECT_EQ(up.value.value, 0x0237u);
  EXPECT_EQ(up.value.size, 2);
  auto ab = decode_sdo_response(parse("581#8000200000000206"));
  ASSERT_TRUE(ab.ok());
  EXPECT_EQ(ab.value.kind, SdoKind::abort);
  EXPECT_EQ(ab.value.value, sdo_abort::kNoObject);
  EXPECT_EQ(sdo_abort_name(ab.value.value), "object does not exist");
}

TEST(CanopenCodec, MalformedFramesReturnErrors) {
  struct Case {
    const char* frame;
    DecodeError sdo_request;
  };
  const Case sdo_cases[] = {
      {"602#2B171064", DecodeError::wrong_dlc},
      {"582#2B17106400000000", DecodeError::wrong_cob_id},  // request on the response id
      {"600#2B17106400000000", DecodeError::wrong_cob_id},  // node 0
      {"602#2117100400000000", DecodeError::unsupported},   // segmented download initiate
      {"602#0017100400000000", DecodeError::unsupported},   // download segment
      {"602#4117100400000000", DecodeError::bad_command},   // upload with junk bits
      {"602#8117100400000000", DecodeError::bad_command},   // abort with junk bits
      {"602#E017100400000000", DecodeError::bad_command},   // ccs 7
      {"602#3B17106400000000", DecodeError::bad_command},   // reserved bit 4
  };
  for (const auto& c : sdo_cases) {
    EXPECT_EQ(decode_sdo_request(parse(c.frame)).error, c.sdo_request) << c.frame;
  }
  EXPECT_EQ(decode_sdo_response(parse("581#4117100400000000")).error, DecodeError::unsupported);
  EXPECT_EQ(decode_nmt(parse("000#01")).error, DecodeError::wrong_dlc);
  EXPECT_EQ(decode_nmt(parse("000#0301")).error, DecodeError::bad_command);
  EXPECT_EQ(decode_nmt(parse("000#0180")).error, DecodeError::bad_node_id);
  EXPECT_EQ(decode_nmt(parse("001#0101")).error, DecodeError::wrong_cob_id);
  EXPECT_EQ(decode_heartbeat(parse("701#0505")).error, DecodeError::wrong_dlc);
  EXPECT_EQ(decode_heartbeat(parse("701#33")).error, DecodeError::bad_command);
  EXPECT_EQ(decode_heartbeat(parse("601#05")).error, DecodeError::wrong_cob_id);
  EXPECT_EQ(decode_emcy(parse("081#1023")).error, DecodeError::wrong_dlc);
  EXPECT_EQ(decode_emcy(parse("080#1023030000000000")).error, DecodeError::wrong_cob_id);
  EXPECT_EQ(decode_sync(parse("080#0102")), DecodeError::wrong_dlc);
  hal::CanFrame rtr = parse("701#");
  rtr.rtr = true;
  EXPECT_EQ(decode_heartbeat(rtr).error, DecodeError::remote_frame);
}

TEST(CanopenCodec, DecodesNmtHeartbeatSyncEmcy) {
  auto nmt = decode_nmt(parse("000#8202"));
  ASSERT_TRUE(nmt.ok());
  EXPECT_EQ(nmt.value.command, NmtCommand::reset_communication);
  EXPECT_EQ(nmt.value.node, 2);
  auto hb = decode_heartbeat(parse("702#85"));  // toggle bit set
  ASSERT_TRUE(hb.ok());
  EXPECT_EQ(hb.value.state, NmtState::operational);
  EXPECT_EQ(hb.value.node, 2);
  EXPECT_EQ(decode_sync(parse("080#")), DecodeError::none);
  EXPECT_EQ(decode_sync(parse("080#07")), DecodeError::none);
  auto e = decode_emcy(parse("082#0573200102030405"));
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e.value.node, 2);
  EXPECT_EQ(e.value.error_code, 0x7305);
  EXPECT_EQ(e.value.error_register, 0x20);
  EXPECT_EQ(e.value.vendor[4], 0x05);
  EXPECT_EQ(emcy_name(0x7305), "incremental encoder 1 fault");
}

TEST(CanopenCodec, ClassifiesThePredefinedConnectionSet) {
  EXPECT_EQ(classify(0x000).function, FunctionCode::nmt);
  EXPECT_EQ(classify(0x080).function, FunctionCode::sync);
  EXPECT_EQ(classify(0x081).function, FunctionCode::emcy);
  EXPECT_EQ(classify(0x181).function, FunctionCode::tpdo1);
  EXPECT_EQ(classify(0x202).function, FunctionCode::rpdo1);
  EXPECT_EQ(classify(0x282).function, FunctionCode::tpdo2);
  EXPECT_EQ(classify(0x5FF).function, FunctionCode::sdo_tx);
  EXPECT_EQ(classify(0x5FF).node, 127);
  EXPECT_EQ(classify(0x601).function, FunctionCode::sdo_rx);
  EXPECT_EQ(classify(0x77F).function, FunctionCode::heartbeat);
  EXPECT_EQ(classify(0x700).function, FunctionCode::unknown);
  EXPECT_EQ(classify(0x7E5).function, FunctionCode::unknown);  // LSS
  EXPECT_EQ(classify(0x800).function, FunctionCode::unknown);
}

TEST(CanopenCodec, PdoPackingFollowsTheMapping) {
  PdoMapping tpdo1;
  tpdo1.entries[0] = mapping_entry(0x6041, 0, 16);
  tpdo1.entries[1] = mapping_entry(0x6064, 0, 32);
  tpdo1.count = 2;
  EXPECT_EQ(tpdo1.entries[1], 0x60640020u);
  const std::uint32_t values[] = {0x1237, static_cast<std::uint32_t>(-2)};
  hal::CanFrame f = hal::make_frame(0x181);
  ASSERT_EQ(pack_pdo(tpdo1, values, f), DecodeError::none);
  EXPECT_EQ(print(f), "181#3712FEFFFFFF");
  std::uint32_t out[2] = {};
  ASSERT_EQ(unpack_pdo(tpdo1, f, out), DecodeError::none);
  EXPECT_EQ(out[0], 0x1237u);
  EXPECT_EQ(static_cast<std::int32_t>(out[1]), -2);
  f.dlc = 5;
  EXPECT_EQ(unpack_pdo(tpdo1, f, out), DecodeError::wrong_dlc);

  PdoMapping bad;
  bad.entries[0] = mapping_entry(0x6041, 0, 12);
  bad.count = 1;
  const std::uint32_t one[] = {1};
  EXPECT_EQ(pack_pdo(bad, one, f), DecodeError::bad_mapping);
  PdoMapping too_long;
  too_long.count = 3;
  for (auto& e : too_long.entries)
    e = mapping_entry(0x6064, 0, 32);
  EXPECT_FALSE(too_long.total_bits().ok());
}

TEST(Cia402, StatuswordsDecodeToStates) {
  using cia402::State;
  struct Case {
    std::uint16_t sw;
    State state;
  };
  const Case cases[] = {
      {0x0000, State::not_ready_to_switch_on}, {0x0250, State::switch_on_disabled},
      {0x0231, State::ready_to_switch_on},     {0x0233, State::switched_on},
      {0x0637, State::operation_enabled},      {0x0217, State::quick_stop_active},
      {0x021F, State::fault_reaction_active},  {0x0218, State::fault},
  };
  for (const auto& c : cases) {
    EXPECT_EQ(cia402::decode_statusword(c.sw), c.state) << std::hex << c.sw;
    EXPECT_EQ(cia402::decode_statusword(cia402::statusword_bits(c.state)), c.state);
  }
  using cia402::Command;
  EXPECT_EQ(cia402::decode_controlword(0x06, false), Command::shutdown);
  EXPECT_EQ(cia402::decode_controlword(0x07, false), Command::switch_on);
  EXPECT_EQ(cia402::decode_controlword(0x0F, false), Command::enable_operation);
  EXPECT_EQ(cia402::decode_controlword(0x02, false), Command::quick_stop);
  EXPECT_EQ(cia402::decode_controlword(0x00, false), Command::disable_voltage);
  EXPECT_EQ(cia402::decode_controlword(0x80, true), Command::fault_reset);
}

}  // namespace
}  // namespace amr::firmware_if::canopen
