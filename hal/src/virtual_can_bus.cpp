#include "amr/hal/virtual_can_bus.hpp"

#include <time.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

namespace amr::hal {
namespace {

// Slot header layout: id (32 bits) | dlc (8) | flags (8) | sender port (16).
constexpr std::uint64_t kFlagExtended = 1;
constexpr std::uint64_t kFlagRtr = 2;

std::uint64_t pack_header(const CanFrame& f, std::uint16_t sender) noexcept {
  const std::uint64_t flags = (f.extended ? kFlagExtended : 0) | (f.rtr ? kFlagRtr : 0);
  return static_cast<std::uint64_t>(f.id) | (static_cast<std::uint64_t>(f.dlc) << 32) |
         (flags << 40) | (static_cast<std::uint64_t>(sender) << 48);
}

void sleep_briefly() noexcept {
  timespec ts{0, 20'000};  // 20 us: far below a control period, cheap for the host
  nanosleep(&ts, nullptr);
}

core::Nanoseconds wall_now() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return core::Nanoseconds(static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec);
}

}  // namespace

VirtualCanHub::VirtualCanHub(const core::Clock& clock, std::size_t capacity)
    : clock_(clock), slots_(std::bit_ceil(std::max<std::size_t>(capacity, 16))) {
  mask_ = slots_.size() - 1;
}

VirtualCanHub::~VirtualCanHub() = default;

std::unique_ptr<VirtualCanBus> VirtualCanHub::connect(std::string name, std::uint64_t loss_seed) {
  const auto id = next_port_id_.fetch_add(1, std::memory_order_relaxed);
  return std::unique_ptr<VirtualCanBus>(new VirtualCanBus(*this, std::move(name), id, loss_seed));
}

void VirtualCanHub::set_bus_off(bool off) noexcept {
  bus_off_.store(off, std::memory_order_release);
}

void VirtualCanHub::set_latency(core::Nanoseconds latency) noexcept {
  latency_ns_.store(std::max<std::int64_t>(0, latency.count()), std::memory_order_release);
}

std::uint64_t VirtualCanHub::publish(const CanFrame& frame, std::uint16_t sender) noexcept {
  const std::uint64_t pos = head_.fetch_add(1, std::memory_order_acq_rel);
  Slot& slot = slots_[pos & mask_];
  std::uint64_t payload = 0;
  std::memcpy(&payload, frame.data.data(), sizeof payload);
  const std::int64_t due = clock_.now().count() + latency_ns_.load(std::memory_order_acquire);
  // Seqlock write: odd marker, then the words (release: ordered after the marker), then even.
  slot.seq.store(2 * pos + 1, std::memory_order_relaxed);
  slot.header.store(pack_header(frame, sender), std::memory_order_release);
  slot.payload.store(payload, std::memory_order_release);
  slot.stamp_ns.store(due, std::memory_order_release);
  slot.seq.store(2 * pos + 2, std::memory_order_release);
  return pos;
}

VirtualCanBus::VirtualCanBus(VirtualCanHub& hub, std::string name, std::uint16_t id,
                             std::uint64_t seed)
    : hub_(hub),
      name_(std::move(name)),
      id_(id),
      cursor_(hub.head_.load(std::memory_order_acquire)),
      rng_(seed == 0 ? 0x9E3779B97F4A7C15ULL : seed) {}

SendStatus VirtualCanBus::send(const CanFrame& frame) noexcept {
  const bool id_ok = frame.extended ? frame.id <= 0x1FFFFFFF : frame.id <= 0x7FF;
  if (frame.dlc > 8 || !id_ok) {
    counters_.tx_dropped.fetch_add(1, std::memory_order_relaxed);
    return SendStatus::invalid;
  }
  if (hub_.bus_off() || port_bus_off_.load(std::memory_order_acquire)) {
    counters_.tx_dropped.fetch_add(1, std::memory_order_relaxed);
    if (!sender_saw_bus_off_) {
      counters_.bus_off_events.fetch_add(1, std::memory_order_relaxed);
    }
    sender_saw_bus_off_ = true;
    return SendStatus::bus_off;
  }
  sender_saw_bus_off_ = false;
  if (silent_.load(std::memory_order_acquire)) {
    counters_.tx_dropped.fetch_add(1, std::memory_order_relaxed);
    return SendStatus::ok;  // an unplugged node does not know its frames go nowhere
  }
  hub_.publish(frame, id_);
  counters_.tx_frames.fetch_add(1, std::memory_order_relaxed);
  return SendStatus::ok;
}

void VirtualCanBus::set_loss_rate(double rate) noexcept {
  const double r = std::clamp(std::isfinite(rate) ? rate : 0.0, 0.0, 1.0);
  loss_threshold_.store(static_cast<std::uint32_t>(std::min(r * 4294967296.0, 4294967295.0)),
                        std::memory_order_release);
}

bool VirtualCanBus::next_random_loss() noexcept {
  const std::uint32_t threshold = loss_threshold_.load(std::memory_order_acquire);
  if (threshold == 0) {
    return false;
  }
  // xorshift64*: deterministic for a given seed and frame sequence.
  rng_ ^= rng_ >> 12;
  rng_ ^= rng_ << 25;
  rng_ ^= rng_ >> 27;
  const std::uint64_t r = rng_ * 0x2545F4914F6CDD1DULL;
  return static_cast<std::uint32_t>(r >> 32) < threshold;
}

void VirtualCanBus::flush() noexcept {
  cursor_ = hub_.head_.load(std::memory_order_acquire);
}

ReceiveStatus VirtualCanBus::try_receive(CanFrame& out) noexcept {
  const bool off = hub_.bus_off() || port_bus_off_.load(std::memory_order_acquire);
  const bool silent = silent_.load(std::memory_order_acquire);
  for (;;) {
    const std::uint64_t head = hub_.head_.load(std::memory_order_acquire);
    if (head - cursor_ > hub_.slots_.size()) {  // lapped: the ring overwrote unread frames
      counters_.rx_dropped.fetch_add(head - cursor_, std::memory_order_relaxed);
      cursor_ = head;
    }
    if (cursor_ == head) {
      return off ? ReceiveStatus::bus_off : ReceiveStatus::timeout;
    }
    VirtualCanHub::Slot& slot = hub_.slots_[cursor_ & hub_.mask_];
    const std::uint64_t want = 2 * cursor_ + 2;
    const std::uint64_t s1 = slot.seq.load(std::memory_order_acquire);
    if (s1 < want) {  // claimed but not yet complete: keep order, try later
      return off ? ReceiveStatus::bus_off : ReceiveStatus::timeout;
    }
    const std::uint64_t header = slot.header.load(std::memory_order_acquire);
    const std::uint64_t payload = slot.payload.load(std::memory_order_acquire);
    const std::int64_t stamp = slot.stamp_ns.load(std::memory_order_acquire);
    const std::uint64_t s2 = slot.seq.load(std::memory_order_relaxed);
    if (s1 != want || s2 != want) {  // overwritten by a newer lap: lost to this reader
      counters_.rx_dropped.fetch_add(1, std::memory_order_relaxed);
      ++cursor_;
      continue;
    }
    if (stamp > hub_.clock_.now().count()) {  // injected latency: not delivered yet
      return off ? ReceiveStatus::bus_off : ReceiveStatus::timeout;
    }
    ++cursor_;
    const auto sender = static_cast<std::uint16_t>(header >> 48);
    if (sender == id_ || off || silent) {
      continue;  // a node never receives its own frames; an off or unplugged node hears nothing
    }
    CanFrame f;
    f.id = static_cast<std::uint32_t>(header & 0xFFFFFFFFu);
    f.dlc = static_cast<std::uint8_t>((header >> 32) & 0xFF);
    const std::uint64_t flags = (header >> 40) & 0xFF;
    f.extended = (flags & kFlagExtended) != 0;
    f.rtr = (flags & kFlagRtr) != 0;
    std::memcpy(f.data.data(), &payload, sizeof payload);
    f.timestamp = core::Nanoseconds(stamp);
    if (!passes(std::span<const CanFilter>(filters_.data(), filter_count_), f)) {
      continue;
    }
    if (next_random_loss()) {
      counters_.injected_losses.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    out = f;
    counters_.rx_frames.fetch_add(1, std::memory_order_relaxed);
    return ReceiveStatus::frame;
  }
}

ReceiveStatus VirtualCanBus::receive(CanFrame& out, core::Nanoseconds timeout) noexcept {
  ReceiveStatus status = try_receive(out);
  if (status != ReceiveStatus::timeout || timeout.count() <= 0) {
    return status;
  }
  const core::Nanoseconds deadline = wall_now() + timeout;
  while (wall_now() < deadline) {
    sleep_briefly();
    status = try_receive(out);
    if (status != ReceiveStatus::timeout) {
      return status;
    }
  }
  return ReceiveStatus::timeout;
}

core::Status VirtualCanBus::set_filters(std::span<const CanFilter> filters) {
  if (filters.size() > kMaxFilters) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            name_ + ": at most " + std::to_string(kMaxFilters) + " filters, got " +
                                std::to_string(filters.size()));
  }
  std::copy(filters.begin(), filters.end(), filters_.begin());
  filter_count_ = filters.size();
  return {};
}

BusState VirtualCanBus::state() const noexcept {
  if (hub_.bus_off() || port_bus_off_.load(std::memory_order_acquire)) {
    return BusState::bus_off;
  }
  return BusState::error_active;
}

CanBusStats VirtualCanBus::stats() const noexcept {
  CanBusStats s;
  s.rx_frames = counters_.rx_frames.load(std::memory_order_relaxed);
  s.tx_frames = counters_.tx_frames.load(std::memory_order_relaxed);
  s.rx_dropped = counters_.rx_dropped.load(std::memory_order_relaxed);
  s.tx_dropped = counters_.tx_dropped.load(std::memory_order_relaxed);
  s.enobufs = counters_.enobufs.load(std::memory_order_relaxed);
  s.bus_off_events = counters_.bus_off_events.load(std::memory_order_relaxed);
  s.injected_losses = counters_.injected_losses.load(std::memory_order_relaxed);
  return s;
}

}  // namespace amr::hal
