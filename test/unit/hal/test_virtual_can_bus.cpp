#include <gtest/gtest.h>

#include <vector>

#include "amr/hal/virtual_can_bus.hpp"
#include "amr/test_support/alloc_counter.hpp"

namespace amr::hal {
namespace {

using core::Nanoseconds;

CanFrame frame(std::uint32_t id, std::uint8_t b0 = 0) {
  return make_frame(id, {b0, 0x11, 0x22});
}

std::vector<CanFrame> drain(CanBus& bus) {
  std::vector<CanFrame> out;
  CanFrame f;
  while (bus.receive(f, Nanoseconds{0}) == ReceiveStatus::frame) {
    out.push_back(f);
  }
  return out;
}

TEST(VirtualCanBus, EveryNodeSeesEveryFrameButItsOwnInBusOrder) {
  core::SimClock clock;
  VirtualCanHub hub(clock);
  auto a = hub.connect("a");
  auto b = hub.connect("b");
  auto c = hub.connect("c");
  ASSERT_EQ(a->send(frame(0x100, 1)), SendStatus::ok);
  ASSERT_EQ(b->send(frame(0x200, 2)), SendStatus::ok);
  ASSERT_EQ(a->send(frame(0x101, 3)), SendStatus::ok);

  const auto at_a = drain(*a);
  ASSERT_EQ(at_a.size(), 1u);
  EXPECT_EQ(at_a[0].id, 0x200u);
  const auto at_b = drain(*b);
  ASSERT_EQ(at_b.size(), 2u);
  EXPECT_EQ(at_b[0].id, 0x100u);
  EXPECT_EQ(at_b[1].id, 0x101u);
  const auto at_c = drain(*c);
  ASSERT_EQ(at_c.size(), 3u);
  EXPECT_EQ(at_c[0].data[0], 1);
  EXPECT_EQ(at_c[1].data[0], 2);
  EXPECT_EQ(at_c[2].data[0], 3);
  EXPECT_EQ(at_c[2].dlc, 3);
  EXPECT_EQ(at_c[2].data[2], 0x22);
  EXPECT_EQ(c->stats().rx_frames, 3u);
  EXPECT_EQ(a->stats().tx_frames, 2u);
}

TEST(VirtualCanBus, TimestampsComeFromTheHubClock) {
  core::SimClock clock(Nanoseconds{5'000});
  VirtualCanHub hub(clock);
  auto a = hub.connect("a");
  auto b = hub.connect("b");
  ASSERT_EQ(a->send(frame(0x1)), SendStatus::ok);
  CanFrame f;
  ASSERT_EQ(b->receive(f, Nanoseconds{0}), ReceiveStatus::frame);
  EXPECT_EQ(f.timestamp, Nanoseconds{5'000});
}

TEST(VirtualCanBus, FiltersUseKernelSemantics) {
  core::SimClock clock;
  VirtualCanHub hub(clock);
  auto a = hub.connect("a");
  auto b = hub.connect("b");
  const CanFilter filters[] = {{0x180, 0x7F0}, {0x701, 0x7FF}};
  ASSERT_TRUE(b->set_filters(filters).ok());
  for (std::uint32_t id : {0x181u, 0x18Fu, 0x190u, 0x701u, 0x702u}) {
    ASSERT_EQ(a->send(frame(id)), SendStatus::ok);
  }
  const auto got = drain(*b);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].id, 0x181u);
  EXPECT_EQ(got[1].id, 0x18Fu);
  EXPECT_EQ(got[2].id, 0x701u);
  std::vector<CanFilter> too_many(VirtualCanBus::kMaxFilters + 1);
  const auto st = b->set_filters(too_many);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("at most 16 filters"), std::string::npos);
}

TEST(VirtualCanBus, InvalidFramesAreRefused) {
  core::SimClock clock;
  VirtualCanHub hub(clock);
  auto a = hub.connect("a");
  CanFrame f = frame(0x800);
  EXPECT_EQ(a->send(f), SendStatus::invalid);
  f.id = 0x10;
  f.dlc = 9;
  EXPECT_EQ(a->send(f), SendStatus::invalid);
  f.dlc = 8;
  f.extended = true;
  f.id = 0x1FFFFFFF;
  EXPECT_EQ(a->send(f), SendStatus::ok);
  EXPECT_EQ(a->stats().tx_dropped, 2u);
}

TEST(VirtualCanBus, LossRateIsSeededAndCounted) {
  core::SimClock clock;
  VirtualCanHub hub(clock, 8192);
  auto tx = hub.connect("tx");
  auto rx1 = hub.connect("rx1", 42);
  auto rx2 = hub.connect("rx2", 42);
  rx1->set_loss_rate(0.05);
  rx2->set_loss_rate(0.05);
  for (int i = 0; i < 4000; ++i) {
    ASSERT_EQ(tx->send(frame(0x100, static_cast<std::uint8_t>(i))), SendStatus::ok);
  }
  const auto got1 = drain(*rx1);
  const auto got2 = drain(*rx2);
  const auto lost = rx1->stats().injected_losses;
  EXPECT_EQ(got1.size() + lost, 4000u);
  EXPECT_GT(lost, 140u);  // 5 % of 4000 = 200, binomial sd ~14
  EXPECT_LT(lost, 260u);
  ASSERT_EQ(got1.size(), got2.size());  // same seed, same frames: same losses
  for (std::size_t i = 0; i < got1.size(); ++i) {
    ASSERT_EQ(got1[i].data[0], got2[i].data[0]);
  }
}

TEST(VirtualCanBus, LatencyDelaysDeliveryOnTheHubClock) {
  core::SimClock clock;
  VirtualCanHub hub(clock);
  auto a = hub.connect("a");
  auto b = hub.connect("b");
  hub.set_latency(std::chrono::milliseconds(2));
  ASSERT_EQ(a->send(frame(0x10)), SendStatus::ok);
  CanFrame f;
  EXPECT_EQ(b->receive(f, Nanoseconds{0}), ReceiveStatus::timeout);
  clock.advance(std::chrono::milliseconds(1));
  EXPECT_EQ(b->receive(f, Nanoseconds{0}), ReceiveStatus::timeout);
  clock.advance(std::chrono::milliseconds(1));
  ASSERT_EQ(b->receive(f, Nanoseconds{0}), ReceiveStatus::frame);
  EXPECT_EQ(f.timestamp, std::chrono::milliseconds(2));
}

TEST(VirtualCanBus, BusOffRefusesSendsAndRecovers) {
  core::SimClock clock;
  VirtualCanHub hub(clock);
  auto a = hub.connect("a");
  auto b = hub.connect("b");
  hub.set_bus_off(true);
  EXPECT_EQ(a->state(), BusState::bus_off);
  EXPECT_EQ(a->send(frame(0x10)), SendStatus::bus_off);
  EXPECT_EQ(a->send(frame(0x10)), SendStatus::bus_off);
  CanFrame f;
  EXPECT_EQ(b->receive(f, Nanoseconds{0}), ReceiveStatus::bus_off);
  EXPECT_EQ(a->stats().bus_off_events, 1u);
  hub.set_bus_off(false);
  EXPECT_EQ(a->state(), BusState::error_active);
  ASSERT_EQ(a->send(frame(0x11)), SendStatus::ok);
  ASSERT_EQ(b->receive(f, Nanoseconds{0}), ReceiveStatus::frame);
  EXPECT_EQ(f.id, 0x11u);

  b->set_bus_off(true);
  EXPECT_EQ(b->send(frame(0x12)), SendStatus::bus_off);
  EXPECT_EQ(a->state(), BusState::error_active);
}

TEST(VirtualCanBus, SilentNodeNeitherSendsNorHears) {
  core::SimClock clock;
  VirtualCanHub hub(clock);
  auto a = hub.connect("a");
  auto b = hub.connect("b");
  b->set_silent(true);
  EXPECT_EQ(b->send(frame(0x20)), SendStatus::ok);
  ASSERT_EQ(a->send(frame(0x21)), SendStatus::ok);
  EXPECT_TRUE(drain(*a).empty());
  EXPECT_TRUE(drain(*b).empty());
  EXPECT_EQ(b->stats().tx_dropped, 1u);
  b->set_silent(false);
  ASSERT_EQ(a->send(frame(0x22)), SendStatus::ok);
  const auto got = drain(*b);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].id, 0x22u);
}

TEST(VirtualCanBus, SlowReaderIsLappedAndCountsDrops) {
  core::SimClock clock;
  VirtualCanHub hub(clock, 16);
  auto a = hub.connect("a");
  auto b = hub.connect("b");
  for (int i = 0; i < 40; ++i) {
    ASSERT_EQ(a->send(frame(0x30, static_cast<std::uint8_t>(i))), SendStatus::ok);
  }
  const auto got = drain(*b);
  EXPECT_EQ(got.size() + b->stats().rx_dropped, 40u);
  EXPECT_GT(b->stats().rx_dropped, 0u);
  ASSERT_EQ(a->send(frame(0x31, 99)), SendStatus::ok);
  const auto after = drain(*b);
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0].data[0], 99);
}

TEST(VirtualCanBus, FlushDropsUnreadFrames) {
  core::SimClock clock;
  VirtualCanHub hub(clock);
  auto a = hub.connect("a");
  auto b = hub.connect("b");
  ASSERT_EQ(a->send(frame(0x40)), SendStatus::ok);
  b->flush();
  ASSERT_EQ(a->send(frame(0x41)), SendStatus::ok);
  const auto got = drain(*b);
  EXPECT_TRUE(got.size() <= 1u);
  ASSERT_FALSE(got.empty());
  EXPECT_EQ(got.back().id, 0x41u);
}

TEST(VirtualCanBus, ReceiveWithTimeoutReturnsTimeoutWhenIdle) {
  core::SteadyClock clock;
  VirtualCanHub hub(clock);
  auto a = hub.connect("a");
  CanFrame f;
  const auto t0 = clock.now();
  EXPECT_EQ(a->receive(f, std::chrono::milliseconds(3)), ReceiveStatus::timeout);
  EXPECT_GE(clock.now() - t0, std::chrono::milliseconds(3));
}

TEST(VirtualCanBus, SendAndPollAllocateNothing) {
  core::SimClock clock;
  VirtualCanHub hub(clock);
  auto a = hub.connect("a");
  auto b = hub.connect("b");
  b->set_loss_rate(0.1);
  hub.set_latency(Nanoseconds{0});
  test_support::AllocationCounter counter;
  CanFrame f;
  int received = 0;
  for (int i = 0; i < 1000; ++i) {
    (void)a->send(frame(0x50));
    while (b->receive(f, Nanoseconds{0}) == ReceiveStatus::frame) {
      ++received;
    }
  }
  EXPECT_EQ(counter.count(), 0u);
  EXPECT_GT(received, 800);
}

}  // namespace
}  // namespace amr::hal
