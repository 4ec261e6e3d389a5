// libFuzzer target: every wheel-module frame decoder, the frame describer, PDO unpacking with
// a fuzzed mapping, and the emulator and the driver fed with the fuzzed frames. Built and run
// by run_fuzz.sh with clang -fsanitize=fuzzer,address,undefined.
#include <cstddef>
#include <cstdint>
#include <memory>

#include "amr/firmware_if/canopen.hpp"
#include "amr/firmware_if/describe.hpp"
#include "amr/firmware_if/emulator/wheel_module_emulator.hpp"
#include "amr/firmware_if/wheel_module_driver.hpp"
#include "amr/hal/virtual_can_bus.hpp"

namespace {

using namespace amr;

struct Rig {
  Rig() : hub(clock, 1024) {
    injector = hub.connect("fuzz");
    emu_port = hub.connect("node1");
    driver_port = hub.connect("master");
    firmware_if::emulator::EmulatorConfig cfg;
    cfg.node_id = 1;
    emu = std::make_unique<firmware_if::emulator::WheelModuleEmulator>(*emu_port, cfg);
    emu->power_on(clock.now());
    firmware_if::DriverConfig dc;
    dc.nodes = {1, 2};
    driver = std::make_unique<firmware_if::WheelModuleDriver>(*driver_port, clock, dc);
  }
  core::SimClock clock;
  hal::VirtualCanHub hub;
  std::unique_ptr<hal::VirtualCanBus> injector, emu_port, driver_port;
  std::unique_ptr<firmware_if::emulator::WheelModuleEmulator> emu;
  std::unique_ptr<firmware_if::WheelModuleDriver> driver;
};

hal::CanFrame frame_from(const std::uint8_t* d, std::size_t n) {
  hal::CanFrame f;
  f.id = n > 1 ? static_cast<std::uint32_t>((d[0] | (d[1] << 8)) & 0x7FF) : 0;
  f.dlc = n > 2 ? static_cast<std::uint8_t>(d[2] % 16) : 0;  // also invalid DLCs 9..15
  f.rtr = n > 3 && (d[3] & 1) != 0;
  for (std::size_t i = 0; i < 8 && 4 + i < n; ++i)
    f.data[i] = d[4 + i];
  return f;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Rig rig;
  namespace co = firmware_if::canopen;
  const hal::CanFrame f = frame_from(data, size);
  (void)co::classify(f.id);
  (void)co::decode_nmt(f);
  (void)co::decode_sync(f);
  (void)co::decode_heartbeat(f);
  (void)co::decode_emcy(f);
  (void)co::decode_sdo_request(f);
  (void)co::decode_sdo_response(f);
  (void)firmware_if::describe(f);
  (void)firmware_if::to_candump(f);
  co::PdoMapping m;
  m.count = size > 12 ? static_cast<std::uint8_t>(data[12] % 10) : 0;
  for (std::size_t i = 0; i < m.entries.size() && 13 + 4 * i + 3 < size; ++i) {
    const std::uint8_t* p = data + 13 + 4 * i;
    m.entries[i] = static_cast<std::uint32_t>(p[0] | (p[1] << 8) | (p[2] << 16)) |
                   (static_cast<std::uint32_t>(p[3]) << 24);
  }
  std::uint32_t values[8] = {};
  if (m.count <= 8) {
    (void)co::unpack_pdo(m, f, std::span<std::uint32_t>(values, m.count));
    hal::CanFrame out;
    (void)co::pack_pdo(m, std::span<const std::uint32_t>(values, m.count), out);
  }
  // Through the bus into the emulator (SDO server, NMT, PDO, SYNC) and the driver.
  if (f.dlc <= 8) {
    (void)rig.injector->send(f);
    rig.clock.advance(std::chrono::milliseconds(1));
    rig.emu->step(rig.clock.now());
    (void)rig.driver->poll_boot(rig.clock.now());
  }
  return 0;
}
