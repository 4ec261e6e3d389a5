#include <gtest/gtest.h>

#include <vector>

#include "amr/firmware_if/emulator/wheel_module_emulator.hpp"
#include "amr/hal/virtual_can_bus.hpp"

namespace amr::firmware_if::emulator {
namespace {

using canopen::NmtState;
using cia402::State;
using core::Nanoseconds;

// The test plays the master on its own port and steps the emulator on a simulated clock.
struct EmulatorBench {
  EmulatorBench() : hub(clock) {
    master = hub.connect("master");
    port = hub.connect("node1");
    EmulatorConfig cfg;
    cfg.node_id = 1;
    emu = std::make_unique<WheelModuleEmulator>(*port, cfg);
    emu->power_on(clock.now());
  }
  std::vector<hal::CanFrame> step(int ms = 1) {
    for (int i = 0; i < ms; ++i) {
      clock.advance(std::chrono::milliseconds(1));
      emu->step(clock.now());
    }
    std::vector<hal::CanFrame> out;
    hal::CanFrame f;
    while (master->receive(f, Nanoseconds{0}) == hal::ReceiveStatus::frame)
      out.push_back(f);
    return out;
  }
  /// Sends an SDO request and returns the response frame (fails the test if none).
  hal::CanFrame sdo(const hal::CanFrame& request) {
    EXPECT_EQ(master->send(request), hal::SendStatus::ok);
    for (const auto& f : step()) {
      if (f.id == 0x581)
        return f;
    }
    ADD_FAILURE() << "no SDO response";
    return {};
  }
  std::uint32_t abort_code(const hal::CanFrame& f) {
    const auto d = canopen::decode_sdo_response(f);
    return d.ok() && d.value.kind == canopen::SdoKind::abort ? d.value.value : 0;
  }
  void rpdo(std::uint16_t cw, std::int32_t target) {
    const auto t = static_cast<std::uint32_t>(target);
    (void)master->send(hal::make_frame(
        0x201, {static_cast<std::uint8_t>(cw), static_cast<std::uint8_t>(cw >> 8),
                static_cast<std::uint8_t>(t), static_cast<std::uint8_t>(t >> 8),
                static_cast<std::uint8_t>(t >> 16), static_cast<std::uint8_t>(t >> 24)}));
    (void)master->send(canopen::encode_sync());
  }
  void configure_rpdo1_with_target() {
    using canopen::encode_sdo_download;
    sdo(encode_sdo_download(1, 0x1400, 1, 0x80000201, 4));
    sdo(encode_sdo_download(1, 0x1600, 0, 0, 1));
    sdo(encode_sdo_download(1, 0x1600, 2, 0x60FF0020, 4));
    sdo(encode_sdo_download(1, 0x1600, 0, 2, 1));
    sdo(encode_sdo_download(1, 0x1400, 2, 1, 1));
    sdo(encode_sdo_download(1, 0x1400, 1, 0x201, 4));
  }
  core::SimClock clock;
  hal::VirtualCanHub hub;
  std::unique_ptr<hal::VirtualCanBus> master, port;
  std::unique_ptr<WheelModuleEmulator> emu;
};

TEST(WheelModuleEmulator, BootsIntoPreOperationalWithABootUpMessage) {
  core::SimClock clock;
  hal::VirtualCanHub hub(clock);
  auto master = hub.connect("master");
  auto port = hub.connect("node5");
  EmulatorConfig cfg;
  cfg.node_id = 5;
  WheelModuleEmulator emu(*port, cfg);
  emu.power_on(clock.now());
  hal::CanFrame f;
  ASSERT_EQ(master->receive(f, Nanoseconds{0}), hal::ReceiveStatus::frame);
  EXPECT_EQ(f.id, 0x705u);
  EXPECT_EQ(f.dlc, 1);
  EXPECT_EQ(f.data[0], 0x00);
  EXPECT_EQ(emu.snapshot().nmt, NmtState::pre_operational);
  EXPECT_EQ(emu.snapshot().state, State::switch_on_disabled);
}

TEST(WheelModuleEmulator, SdoServerReadsWritesAndAbortsPerCia301) {
  EmulatorBench b;
  using canopen::encode_sdo_download;
  using canopen::encode_sdo_upload_request;
  namespace ab = canopen::sdo_abort;
  const auto up = canopen::decode_sdo_response(b.sdo(encode_sdo_upload_request(1, 0x1000, 0)));
  ASSERT_TRUE(up.ok());
  EXPECT_EQ(up.value.value, 0x00020192u);
  EXPECT_EQ(up.value.size, 4);
  EXPECT_EQ(b.sdo(encode_sdo_download(1, 0x1017, 0, 100, 2)).data[0], 0x60);
  EXPECT_EQ(b.emu->dictionary().get(0x1017, 0), 100u);
  EXPECT_EQ(b.abort_code(b.sdo(encode_sdo_download(1, 0x1017, 0, 100, 4))), ab::kLengthMismatch);
  EXPECT_EQ(b.abort_code(b.sdo(encode_sdo_download(1, 0x1000, 0, 1, 4))), ab::kReadOnly);
  EXPECT_EQ(b.abort_code(b.sdo(encode_sdo_upload_request(1, 0x2000, 0))), ab::kNoObject);
  EXPECT_EQ(b.abort_code(b.sdo(encode_sdo_upload_request(1, 0x1017, 9))), ab::kNoSubindex);
  EXPECT_EQ(b.abort_code(b.sdo(encode_sdo_download(1, 0x6060, 0, 1, 1))), ab::kValueRange);
  // Mapping changes need the PDO disabled first, then valid mappable objects.
  EXPECT_EQ(b.abort_code(b.sdo(encode_sdo_download(1, 0x1A00, 0, 0, 1))), ab::kDeviceState);
  EXPECT_EQ(b.sdo(encode_sdo_download(1, 0x1800, 1, 0x80000181, 4)).data[0], 0x60);
  EXPECT_EQ(b.sdo(encode_sdo_download(1, 0x1A00, 0, 0, 1)).data[0], 0x60);
  EXPECT_EQ(b.abort_code(b.sdo(encode_sdo_download(1, 0x1A00, 1, 0x10170010, 4))),
            ab::kNotMappable);
  EXPECT_EQ(b.abort_code(b.sdo(encode_sdo_download(1, 0x1A00, 1, 0x60640010, 4))),
            ab::kNotMappable);
  // Segmented transfers are refused with "command specifier not valid".
  hal::CanFrame seg = encode_sdo_download(1, 0x1017, 0, 0, 4);
  seg.data[0] = 0x21;
  EXPECT_EQ(b.abort_code(b.sdo(seg)), ab::kBadCommand);
  EXPECT_GT(b.emu->snapshot().malformed_frames, 0u);
}

TEST(WheelModuleEmulator, HeartbeatProducerFollows1017) {
  EmulatorBench b;
  b.sdo(canopen::encode_sdo_download(1, 0x1017, 0, 50, 2));
  int beats = 0;
  for (const auto& f : b.step(500)) {
    if (f.id == 0x701) {
      EXPECT_EQ(f.data[0], 0x7F);  // pre-operational
      ++beats;
    }
  }
  EXPECT_GE(beats, 9);
  EXPECT_LE(beats, 11);
}

TEST(WheelModuleEmulator, Cia402PowerStateMachineViaRpdoAndSync) {
  EmulatorBench b;
  b.configure_rpdo1_with_target();
  (void)b.master->send(canopen::encode_nmt(canopen::NmtCommand::start, 1));
  b.step();
  EXPECT_EQ(b.emu->snapshot().nmt, NmtState::operational);
  b.rpdo(0x0F, 0);  // enable operation straight from switch on disabled: not allowed
  b.step();
  EXPECT_EQ(b.emu->snapshot().state, State::switch_on_disabled);
  b.rpdo(0x06, 0);
  b.step();
  EXPECT_EQ(b.emu->snapshot().state, State::ready_to_switch_on);
  b.rpdo(0x07, 0);
  b.step();
  EXPECT_EQ(b.emu->snapshot().state, State::switched_on);
  b.rpdo(0x0F, 500);
  b.step();
  EXPECT_EQ(b.emu->snapshot().state, State::operation_enabled);
  for (int i = 0; i < 100; ++i) {
    b.rpdo(0x0F, 500);
    b.step(10);
  }
  EXPECT_NEAR(b.emu->snapshot().velocity, 500, 1);
  EXPECT_NE(b.emu->snapshot().statusword & cia402::kSwTargetReached, 0);
  b.rpdo(0x02, 500);  // quick stop
  b.step(200);
  EXPECT_EQ(b.emu->snapshot().state, State::quick_stop_active);
  EXPECT_EQ(b.emu->snapshot().velocity, 0.0);
}

TEST(WheelModuleEmulator, MotorRespectsTheProfileAcceleration) {
  EmulatorBench b;
  b.configure_rpdo1_with_target();
  b.sdo(canopen::encode_sdo_download(1, 0x6083, 0, 1000, 4));  // rpm/s
  (void)b.master->send(canopen::encode_nmt(canopen::NmtCommand::start, 1));
  for (int cw : {0x06, 0x07, 0x0F}) {
    b.rpdo(static_cast<std::uint16_t>(cw), 0);
    b.step();
  }
  ASSERT_EQ(b.emu->snapshot().state, State::operation_enabled);
  for (int i = 0; i < 50; ++i) {  // 0.5 s at 1000 rpm/s: at most 500 rpm
    b.rpdo(0x0F, 3000);
    b.step(10);
  }
  const double v = b.emu->snapshot().velocity;
  EXPECT_LE(v, 500.0);
  EXPECT_GE(v, 480.0);  // first-order lag of 10 ms behind the ramp
}

TEST(WheelModuleEmulator, HeartbeatConsumerQuickStopsWhenTheMasterFallsSilent) {
  EmulatorBench b;
  b.configure_rpdo1_with_target();
  b.sdo(canopen::encode_sdo_download(1, 0x1016, 1, (0x7Fu << 16) | 300, 4));
  b.sdo(canopen::encode_sdo_download(1, 0x6007, 0, 3, 2));
  (void)b.master->send(canopen::encode_nmt(canopen::NmtCommand::start, 1));
  for (int cw : {0x06, 0x07, 0x0F}) {
    (void)b.master->send(canopen::encode_heartbeat(0x7F, NmtState::operational));
    b.rpdo(static_cast<std::uint16_t>(cw), 200);
    b.step();
  }
  for (int i = 0; i < 30; ++i) {
    (void)b.master->send(canopen::encode_heartbeat(0x7F, NmtState::operational));
    b.rpdo(0x0F, 200);
    b.step(10);
  }
  ASSERT_NEAR(b.emu->snapshot().velocity, 200, 1);
  // Master silent from now on (no heartbeat, no RPDO).
  bool emcy = false;
  int ms = 0;
  while (b.emu->snapshot().state == State::operation_enabled && ms < 1000) {
    for (const auto& f : b.step())
      emcy = emcy || (f.id == 0x81 && f.data[0] == 0x30 && f.data[1] == 0x81);
    ++ms;
  }
  EXPECT_EQ(b.emu->snapshot().state, State::quick_stop_active);
  EXPECT_TRUE(b.emu->snapshot().heartbeat_consumer_expired);
  EXPECT_TRUE(emcy) << "EMCY 0x8130";
  EXPECT_GE(ms, 290);
  EXPECT_LE(ms, 301);
  b.step(150);
  EXPECT_EQ(b.emu->snapshot().velocity, 0.0);
}

TEST(WheelModuleEmulator, RpdoDeadlineStopsTheWheel) {
  EmulatorBench b;
  b.configure_rpdo1_with_target();
  b.sdo(canopen::encode_sdo_download(1, 0x1400, 5, 100, 2));
  b.sdo(canopen::encode_sdo_download(1, 0x6007, 0, 1, 2));  // fault on connection loss
  (void)b.master->send(canopen::encode_nmt(canopen::NmtCommand::start, 1));
  for (int cw : {0x06, 0x07, 0x0F}) {
    b.rpdo(static_cast<std::uint16_t>(cw), 100);
    b.step();
  }
  ASSERT_EQ(b.emu->snapshot().state, State::operation_enabled);
  b.step(150);
  EXPECT_TRUE(b.emu->snapshot().rpdo_deadline_expired);
  EXPECT_EQ(b.emu->snapshot().state, State::fault);
  EXPECT_EQ(b.emu->snapshot().error_code, 0x8250);
}

TEST(WheelModuleEmulator, NmtStopSilencesEverythingButNmt) {
  EmulatorBench b;
  (void)b.master->send(canopen::encode_nmt(canopen::NmtCommand::stop, 0));
  b.step();
  EXPECT_EQ(b.emu->snapshot().nmt, NmtState::stopped);
  (void)b.master->send(canopen::encode_sdo_upload_request(1, 0x1000, 0));
  EXPECT_TRUE(b.step(5).empty());
  (void)b.master->send(canopen::encode_nmt(canopen::NmtCommand::reset_communication, 1));
  const auto frames = b.step();
  ASSERT_FALSE(frames.empty());
  EXPECT_EQ(frames[0].id, 0x701u);
  EXPECT_EQ(b.emu->snapshot().nmt, NmtState::pre_operational);
}

}  // namespace
}  // namespace amr::firmware_if::emulator
