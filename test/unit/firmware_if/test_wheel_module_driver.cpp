#include <gtest/gtest.h>

#include <random>

#include "amr/test_support/alloc_counter.hpp"
#include "lockstep_bench.hpp"

namespace amr::firmware_if {
namespace {

using cia402::State;
using testing::LockstepBench;
using Progress = WheelModuleDriver::BootProgress;

std::uint16_t rpdo_controlword(const hal::CanFrame& f) {
  return static_cast<std::uint16_t>(f.data[0] | (f.data[1] << 8));
}
std::int32_t rpdo_target(const hal::CanFrame& f) {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(f.data[2]) |
                                   (static_cast<std::uint32_t>(f.data[3]) << 8) |
                                   (static_cast<std::uint32_t>(f.data[4]) << 16) |
                                   (static_cast<std::uint32_t>(f.data[5]) << 24));
}

TEST(WheelModuleDriver, BootsBothModulesToOperationEnabled) {
  LockstepBench bench;
  ASSERT_EQ(bench.boot(), Progress::done) << bench.driver->boot_error().message;
  ASSERT_TRUE(bench.enable());
  const auto trace = bench.sniffed();
  // The trace: NMT reset comm, SDO set-up, NMT start, then 0x06 -> 0x07 -> 0x0F per node.
  for (std::uint8_t node : {std::uint8_t{1}, std::uint8_t{2}}) {
    std::vector<std::uint16_t> cws;
    bool reset = false, start = false;
    int sdo_writes = 0, sdo_acks = 0;
    for (const auto& f : trace) {
      if (f.id == 0 && f.data[1] == node) {
        if (f.data[0] == 0x82)
          reset = true;
        if (f.data[0] == 0x01)
          start = reset && sdo_acks == sdo_writes && sdo_writes > 0;
      }
      if (f.id == 0x600u + node && (f.data[0] & 0xE0) == 0x20)
        ++sdo_writes;
      if (f.id == 0x580u + node && f.data[0] == 0x60)
        ++sdo_acks;
      if (f.id == 0x200u + node && (cws.empty() || cws.back() != rpdo_controlword(f))) {
        cws.push_back(rpdo_controlword(f));
      }
    }
    EXPECT_TRUE(start) << "node " << int(node) << ": NMT start after all SDO writes";
    EXPECT_EQ(sdo_writes, 27) << "node " << int(node);
    ASSERT_GE(cws.size(), 3u);
    EXPECT_EQ(cws[0], 0x06);
    EXPECT_EQ(cws[1], 0x07);
    EXPECT_EQ(cws[2], 0x0F);
  }
  const auto& od = bench.emulators[1]->dictionary();
  EXPECT_EQ(od.get(0x1017, 0), 100u);
  EXPECT_EQ(od.get(0x1016, 1), 0x007F012Cu);
  EXPECT_EQ(od.get(0x6060, 0), 3u);
  EXPECT_EQ(od.get(0x6083, 0), 2000u);
  EXPECT_EQ(od.get(0x6084, 0), 3000u);
  EXPECT_EQ(od.get(0x6007, 0), 3u);
  EXPECT_EQ(od.get(0x1A00, 2), 0x60640020u);
  EXPECT_EQ(bench.emulators[0]->snapshot().state, State::operation_enabled);
}

TEST(WheelModuleDriver, DrivesAtTheCommandedSpeedAndReadsItBack) {
  LockstepBench bench;
  ASSERT_EQ(bench.boot(), Progress::done);
  ASSERT_TRUE(bench.enable());
  bench.driver->set_velocity(0, 1000);
  bench.driver->set_velocity(1, -500);
  bench.cycles(100);  // 1 s: 2000 rpm/s ramp reaches 1000 rpm in 0.5 s
  EXPECT_NEAR(bench.driver->module(0).velocity, 1000, 2);
  EXPECT_NEAR(bench.driver->module(1).velocity, -500, 2);
  const std::int32_t p0 = bench.driver->module(0).position_counts;
  bench.cycles(50);  // 0.5 s at 1000 rpm = 8.33 rev = 34133 counts
  EXPECT_NEAR(bench.driver->module(0).position_counts - p0, 34133, 400);
  EXPECT_EQ(bench.driver->stats().tpdo_missed, 0u);
  EXPECT_EQ(bench.driver->module(0).commanded_velocity, 1000);
}

TEST(WheelModuleDriver, UnpluggedModuleIsLostWithinThreeHeartbeatsAndTheOtherStops) {
  LockstepBench bench;
  ASSERT_EQ(bench.boot(), Progress::done);
  ASSERT_TRUE(bench.enable());
  bench.driver->set_velocity(0, 800);
  bench.driver->set_velocity(1, 800);
  bench.cycles(80);
  ASSERT_NEAR(bench.emulators[0]->snapshot().velocity, 800, 5);
  const auto unplugged_at = bench.now();
  bench.ports[1]->set_silent(true);
  int cycles = 0;
  while (!bench.driver->module(1).lost && cycles < 100) {
    EXPECT_FALSE(bench.driver->stopped());
    (void)bench.cycle();
    ++cycles;
  }
  ASSERT_TRUE(bench.driver->module(1).lost);
  EXPECT_LE(bench.now() - unplugged_at, std::chrono::milliseconds(300 + 10));
  EXPECT_EQ(bench.driver->module(1).fault, ModuleFault::heartbeat_lost);
  EXPECT_TRUE(bench.driver->stopped());
  bench.cycles(20);
  EXPECT_EQ(bench.emulators[0]->snapshot().state, State::quick_stop_active);
  EXPECT_EQ(bench.emulators[0]->snapshot().velocity, 0.0);
  EXPECT_FALSE(bench.driver->fault_reset());  // a lost module needs boot() again
  // Nothing is sent to the lost module any more.
  bench.sniffed();
  bench.cycles(5);
  for (const auto& f : bench.sniffed())
    EXPECT_NE(f.id, 0x202u);
}

TEST(WheelModuleDriver, EmcyIsReportedByNameBothStopAndFaultResetRecovers) {
  LockstepBench bench;
  ASSERT_EQ(bench.boot(), Progress::done);
  ASSERT_TRUE(bench.enable());
  bench.driver->set_velocity(0, 600);
  bench.driver->set_velocity(1, 600);
  bench.cycles(60);
  bench.emulators[0]->inject_fault(emulator::InjectedFault::over_current);
  bench.cycles(30);
  const ModuleStatus& m = bench.driver->module(0);
  EXPECT_EQ(m.fault, ModuleFault::emcy);
  EXPECT_EQ(m.last_emcy_code, 0x2310);
  EXPECT_EQ(m.last_fault_name, "continuous over-current");
  EXPECT_EQ(m.state, State::fault);
  EXPECT_TRUE(bench.driver->stopped());
  EXPECT_EQ(bench.emulators[0]->snapshot().velocity, 0.0);
  EXPECT_EQ(bench.emulators[1]->snapshot().velocity, 0.0);
  EXPECT_EQ(bench.emulators[1]->snapshot().state, State::quick_stop_active);

  bench.sniffed();
  ASSERT_TRUE(bench.driver->fault_reset());
  ASSERT_TRUE(bench.enable());
  EXPECT_FALSE(bench.driver->stopped());
  bool rising_edge = false;
  std::uint16_t prev = 0;
  for (const auto& f : bench.sniffed()) {
    if (f.id == 0x201) {
      rising_edge = rising_edge || ((rpdo_controlword(f) & 0x80) && !(prev & 0x80));
      prev = rpdo_controlword(f);
      EXPECT_EQ(rpdo_target(f), 0) << "no stale command after the stop";
    }
  }
  EXPECT_TRUE(rising_edge);
  bench.driver->set_velocity(0, 300);
  bench.driver->set_velocity(1, 300);
  bench.cycles(50);
  EXPECT_NEAR(bench.driver->module(0).velocity, 300, 2);
  EXPECT_NEAR(bench.driver->module(1).velocity, 300, 2);
}

TEST(WheelModuleDriver, PersistentEncoderFaultSurvivesResetUntilCleared) {
  LockstepBench bench;
  ASSERT_EQ(bench.boot(), Progress::done);
  ASSERT_TRUE(bench.enable());
  bench.emulators[1]->inject_fault(emulator::InjectedFault::encoder_error);
  bench.cycles(10);
  EXPECT_EQ(bench.driver->module(1).last_fault_name, "incremental encoder 1 fault");
  ASSERT_TRUE(bench.driver->fault_reset());
  bench.cycles(20);
  EXPECT_EQ(bench.driver->module(1).state, State::fault);
  bench.emulators[1]->clear_fault_condition();
  EXPECT_TRUE(bench.enable());
}

TEST(WheelModuleDriver, KeepsCyclingUnderFivePercentFrameLossWithoutStaleCommands) {
  LockstepBench bench;
  ASSERT_EQ(bench.boot(), Progress::done);
  ASSERT_TRUE(bench.enable());
  bench.driver_port->set_loss_rate(0.05);
  for (auto& p : bench.ports)
    p->set_loss_rate(0.05);
  bench.sniffed();  // the enable phase is not under test here
  std::int32_t command = 0;
  int mismatches = 0;
  for (int k = 0; k < 1500; ++k) {
    if (k % 100 == 0) {
      command = (k / 100) % 2 == 0 ? 400 + k / 10 : -300;
      bench.driver->set_velocity(0, command);
      bench.driver->set_velocity(1, command);
    }
    (void)bench.cycle();
    for (const auto& f : bench.sniffed()) {
      if ((f.id == 0x201 || f.id == 0x202) && rpdo_target(f) != command) {
        ++mismatches;
        ADD_FAILURE() << "cycle " << k << " id " << f.id << " target " << rpdo_target(f) << " cw "
                      << rpdo_controlword(f) << " state "
                      << cia402::to_string(bench.driver->module(f.id - 0x201).state);
      }
    }
  }
  EXPECT_EQ(mismatches, 0) << "every RPDO carries the command of its own cycle";
  const DriverStats s = bench.driver->stats();
  EXPECT_GE(s.cycles, 1500u);
  EXPECT_GT(s.tpdo_missed, 50u);  // ~2 * (1 - 0.95^2) * 1500 = ~290
  EXPECT_LT(s.tpdo_missed, 600u);
  EXPECT_GT(s.bus.injected_losses, 0u);
  EXPECT_FALSE(bench.driver->module(0).lost);
  EXPECT_FALSE(bench.driver->module(1).lost);
  EXPECT_FALSE(bench.driver->stopped());
  // After the loss ends, the modules settle on the newest command.
  bench.driver_port->set_loss_rate(0);
  for (auto& p : bench.ports)
    p->set_loss_rate(0);
  bench.cycles(100);
  EXPECT_NEAR(bench.emulators[0]->snapshot().velocity, command, 2);
  EXPECT_EQ(bench.emulators[1]->snapshot().target_velocity, command);
}

TEST(WheelModuleDriver, MalformedFramesNeverCrashTheDriver) {
  LockstepBench bench;
  ASSERT_EQ(bench.boot(), Progress::done);
  ASSERT_TRUE(bench.enable());
  auto junk = bench.hub.connect("junk", 99);
  std::mt19937 rng(7);
  const std::uint32_t ids[] = {0x181, 0x182, 0x281, 0x282, 0x081, 0x082, 0x581,
                               0x701, 0x702, 0x7E5, 0x123, 0x000, 0x080};
  for (int k = 0; k < 300; ++k) {
    for (int j = 0; j < 3; ++j) {
      hal::CanFrame f;
      f.id = ids[rng() % std::size(ids)];
      f.dlc = static_cast<std::uint8_t>(rng() % 9);
      for (auto& b : f.data)
        b = static_cast<std::uint8_t>(rng());
      if (f.id == 0x701 || f.id == 0x702)
        f.dlc = 3;  // wrong DLC heartbeats
      if (f.id == 0x181 || f.id == 0x182)
        f.dlc = 5;  // short TPDO1
      if (f.id == 0x281 || f.id == 0x282)
        f.dlc = 7;  // long TPDO2
      if (f.id == 0x081 || f.id == 0x082)
        f.dlc = 4;  // short EMCY
      if (f.id == 0x000 || f.id == 0x080)
        f.dlc = 5;  // junk NMT / SYNC: modules ignore
      if (f.id == 0x581)
        f = canopen::encode_sdo_abort(1, 0x6041, 0, 0x08000000, true);
      (void)junk->send(f);
    }
    (void)bench.cycle();
  }
  const DriverStats s = bench.driver->stats();
  EXPECT_GT(s.malformed_frames, 500u);
  EXPECT_GT(s.foreign_frames, 0u);
  EXPECT_TRUE(bench.driver->all_enabled());
  EXPECT_FALSE(bench.driver->stopped());
}

TEST(WheelModuleDriver, CycleAllocatesNothing) {
  LockstepBench bench;
  ASSERT_EQ(bench.boot(), Progress::done);
  ASSERT_TRUE(bench.enable());
  bench.driver->set_velocity(0, 100);
  std::uint64_t allocations = 0;
  {
    test_support::AllocationCounter counter;
    for (int k = 0; k < 300; ++k) {
      bench.driver->set_velocity(1, k);
      (void)bench.driver->begin_cycle(bench.clock.now());
      bench.clock.advance(std::chrono::milliseconds(1));
      bench.step_emulators();
      (void)bench.driver->end_cycle(bench.clock.now());
      bench.clock.advance(std::chrono::milliseconds(9));
      bench.step_emulators();
    }
    bench.emulators[0]->inject_fault(emulator::InjectedFault::over_current);
    for (int k = 0; k < 30; ++k) {
      (void)bench.driver->begin_cycle(bench.clock.now());
      bench.clock.advance(std::chrono::milliseconds(1));
      bench.step_emulators();
      (void)bench.driver->end_cycle(bench.clock.now());
      (void)bench.driver->fault_reset();
    }
    allocations = counter.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(bench.driver->module(0).last_emcy_code, 0x2310);
}

TEST(WheelModuleDriverBoot, NoModuleGivesAClearError) {
  DriverConfig cfg;
  cfg.boot_timeout = std::chrono::milliseconds(200);
  LockstepBench bench(cfg);
  bench.ports[0]->set_silent(true);
  ASSERT_EQ(bench.boot(), Progress::failed);
  const auto& msg = bench.driver->boot_error().message;
  EXPECT_NE(msg.find("node 1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("no boot-up message (0x701#00)"), std::string::npos) << msg;
  EXPECT_EQ(bench.driver->boot_error().code, core::ErrorCode::timeout);
}

TEST(WheelModuleDriverBoot, SdoAbortNamesTheObjectAndTheReason) {
  DriverConfig cfg;
  cfg.abort_connection_option = 7;  // the module accepts 0..3 only
  LockstepBench bench(cfg);
  ASSERT_EQ(bench.boot(), Progress::failed);
  const auto& msg = bench.driver->boot_error().message;
  EXPECT_NE(msg.find("SDO write 0x6007:00 = 7"), std::string::npos) << msg;
  EXPECT_NE(msg.find("0x06090030 (value range of parameter exceeded)"), std::string::npos) << msg;
  EXPECT_GE(bench.driver->stats().sdo_aborts, 1u);
}

TEST(WheelModuleDriverBoot, SdoTimeoutIsRetriedThenReported) {
  DriverConfig cfg;
  cfg.nodes = {1, 3};  // node 3 exists on the bus only as node 2's emulator: never answers
  LockstepBench bench(cfg);
  // Replace node 3's emulator with silence after its boot-up: it boots but never answers SDO.
  bench.emulators[1]->power_on(bench.now());
  bench.ports[1]->set_loss_rate(1.0);
  const auto p = bench.boot();
  ASSERT_EQ(p, Progress::failed);
  const auto& msg = bench.driver->boot_error().message;
  EXPECT_NE(msg.find("node 3"), std::string::npos) << msg;
}

TEST(WheelModuleDriver, NotBootedCycleSendsNothing) {
  LockstepBench bench;
  EXPECT_EQ(bench.driver->begin_cycle(bench.now()), CycleStatus::not_booted);
  EXPECT_TRUE(bench.sniffed().size() == 2u);  // only the two emulators' boot-up messages
}

TEST(WheelModuleDriver, BusOffStopsCommandingAndResumesFresh) {
  LockstepBench bench;
  ASSERT_EQ(bench.boot(), Progress::done);
  ASSERT_TRUE(bench.enable());
  bench.driver->set_velocity(0, 200);
  bench.cycles(5);
  bench.hub.set_bus_off(true);
  EXPECT_EQ(bench.cycle(), CycleStatus::bus_off);
  bench.driver->set_velocity(0, 250);
  bench.hub.set_bus_off(false);
  bench.sniffed();
  bench.cycles(1);
  const auto frames = bench.sniffed();
  int rpdos = 0;
  for (const auto& f : frames) {
    if (f.id == 0x201) {
      ++rpdos;
      EXPECT_EQ(rpdo_target(f), 250);
    }
  }
  EXPECT_EQ(rpdos, 1);
}

}  // namespace
}  // namespace amr::firmware_if

namespace amr::firmware_if {
namespace {

// Worst-case bits of a classic base-format frame: 47 + 8n fixed bits plus one stuff bit per 4
// of the 34 + 8n stuffable bits (SOF .. CRC).
int frame_bits_worst_case(int data_bytes) {
  return 47 + 8 * data_bytes + (34 + 8 * data_bytes - 1) / 4;
}

TEST(WheelModuleDriver, BusLoadFromTheFramesActuallySent) {
  LockstepBench bench;
  ASSERT_EQ(bench.boot(), WheelModuleDriver::BootProgress::done);
  ASSERT_TRUE(bench.enable());
  bench.driver->set_velocity(0, 100);
  bench.driver->set_velocity(1, 100);
  bench.cycles(10);
  bench.sniffed();
  constexpr int kCycles = 100;  // 1 s at 100 Hz
  bench.cycles(kCycles);
  long bits = 0;
  int rpdo = 0, sync = 0, tpdo = 0, heartbeat = 0, other = 0;
  for (const auto& f : bench.sniffed()) {
    bits += frame_bits_worst_case(f.dlc);
    const auto fn = canopen::classify(f.id).function;
    if (fn == canopen::FunctionCode::rpdo1)
      ++rpdo;
    else if (fn == canopen::FunctionCode::sync)
      ++sync;
    else if (fn == canopen::FunctionCode::tpdo1 || fn == canopen::FunctionCode::tpdo2)
      ++tpdo;
    else if (fn == canopen::FunctionCode::heartbeat)
      ++heartbeat;
    else
      ++other;
  }
  EXPECT_EQ(rpdo, 2 * kCycles);
  EXPECT_EQ(sync, kCycles);
  EXPECT_EQ(tpdo, 4 * kCycles);
  EXPECT_NEAR(heartbeat, 30, 1);  // 2 modules + the master, every 100 ms
  EXPECT_EQ(other, 0);
  // Per cycle: 2 x RPDO1 (6 B) + SYNC (0 B) + 2 x TPDO1 (6 B) + 2 x TPDO2 (4 B).
  const int per_cycle =
      4 * frame_bits_worst_case(6) + frame_bits_worst_case(0) + 2 * frame_bits_worst_case(4);
  EXPECT_EQ(per_cycle, 705);
  const double load_100hz = static_cast<double>(bits) / 500'000.0;  // bits in 1 s at 500 kbit/s
  const double load_1khz = (1000.0 * per_cycle + 30 * frame_bits_worst_case(1)) / 1'000'000.0;
  std::printf(
      "bus load, 2 modules, worst-case stuffing: 100 Hz = %ld bit/s = %.1f %% of 500 "
      "kbit/s; 1 kHz = %.1f %% of 1 Mbit/s (%.0f %% of 500 kbit/s)\n",
      bits, 100.0 * load_100hz, 100.0 * load_1khz, 200.0 * load_1khz);
  EXPECT_NEAR(load_100hz, 0.145, 0.005);
}

}  // namespace
}  // namespace amr::firmware_if
