#include <gtest/gtest.h>

#include <atomic>
#include <thread>
#include <vector>

#include "amr/hal/virtual_can_bus.hpp"

namespace amr::hal {
namespace {

using core::Nanoseconds;

// Two writers and two readers run concurrently; each reader must see every frame of the other
// nodes exactly once, every writer's frames in its own order, and both readers the same
// global order (the bus is one wire).
TEST(VirtualCanBusThreaded, ConcurrentWritersAndReadersAgreeOnOneOrder) {
  core::SteadyClock clock;
  VirtualCanHub hub(clock, 1 << 16);
  constexpr int kPerWriter = 20000;
  auto w1 = hub.connect("w1");
  auto w2 = hub.connect("w2");
  auto r1 = hub.connect("r1");
  auto r2 = hub.connect("r2");
  std::atomic<bool> go{false};

  auto writer = [&](VirtualCanBus& bus, std::uint32_t id) {
    while (!go.load(std::memory_order_acquire)) {
    }
    for (std::uint32_t i = 0; i < kPerWriter; ++i) {
      CanFrame f = make_frame(id);
      f.dlc = 4;
      f.data[0] = static_cast<std::uint8_t>(i);
      f.data[1] = static_cast<std::uint8_t>(i >> 8);
      f.data[2] = static_cast<std::uint8_t>(i >> 16);
      while (bus.send(f) != SendStatus::ok) {
      }
    }
  };
  std::vector<std::uint64_t> seen1, seen2;
  auto reader = [&](VirtualCanBus& bus, std::vector<std::uint64_t>& seen) {
    seen.reserve(2 * kPerWriter);
    CanFrame f;
    while (seen.size() < 2u * kPerWriter) {
      if (bus.receive(f, std::chrono::milliseconds(500)) != ReceiveStatus::frame) {
        break;
      }
      const std::uint64_t seq = static_cast<std::uint64_t>(f.data[0]) |
                                (static_cast<std::uint64_t>(f.data[1]) << 8) |
                                (static_cast<std::uint64_t>(f.data[2]) << 16);
      seen.push_back((static_cast<std::uint64_t>(f.id) << 32) | seq);
    }
  };
  std::thread t1(writer, std::ref(*w1), 0x101u);
  std::thread t2(writer, std::ref(*w2), 0x102u);
  std::thread t3(reader, std::ref(*r1), std::ref(seen1));
  std::thread t4(reader, std::ref(*r2), std::ref(seen2));
  go.store(true, std::memory_order_release);
  t1.join();
  t2.join();
  t3.join();
  t4.join();

  ASSERT_EQ(seen1.size(), 2u * kPerWriter) << "dropped " << r1->stats().rx_dropped;
  ASSERT_EQ(seen1, seen2);
  std::uint64_t next[2] = {0, 0};
  for (std::uint64_t v : seen1) {
    const int w = (v >> 32) == 0x101 ? 0 : 1;
    ASSERT_EQ(v & 0xFFFFFFFF, next[w]);
    ++next[w];
  }
  EXPECT_EQ(r1->stats().rx_dropped, 0u);
  // The writers hear each other too.
  CanFrame f;
  int heard = 0;
  while (w1->receive(f, Nanoseconds{0}) == ReceiveStatus::frame) {
    ASSERT_EQ(f.id, 0x102u);
    ++heard;
  }
  EXPECT_EQ(heard, kPerWriter);
}

}  // namespace
}  // namespace amr::hal
