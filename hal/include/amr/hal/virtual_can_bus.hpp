#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "amr/core/clock.hpp"
#include "amr/hal/can_bus.hpp"

namespace amr::hal {

class VirtualCanBus;

/// The wire of an in-process CAN bus: one global, totally ordered frame log that every port
/// reads with its own cursor, so every node sees every frame but its own, in the same order.
///
/// Real-time properties: the log is a preallocated ring of seqlock-protected slots. A send
/// claims a slot with one fetch_add and publishes it with atomic stores; a receive reads with
/// atomic loads. Neither allocates nor takes a lock, so any mix of threads (control loop,
/// emulator threads, a test's sniffer) may use their ports concurrently. A reader that falls a
/// whole ring behind is lapped: it skips to the newest frame and counts the skipped ones as
/// `rx_dropped`, exactly like a socket receive queue overflowing. (A writer could only be
/// overtaken by another writer on the same slot if `capacity` sends were in flight at once.)
///
/// Fault injection (callable from any thread at any time): bus-off of the whole bus, a fixed
/// delivery latency, and per port (see VirtualCanBus) loss rate, bus-off and silence.
class VirtualCanHub {
 public:
  /// `clock` stamps and delivers frames (SteadyClock or a lockstep SimClock); it must outlive
  /// the hub. `capacity` frames (rounded up to a power of two) are kept in the ring.
  explicit VirtualCanHub(const core::Clock& clock, std::size_t capacity = 4096);
  ~VirtualCanHub();
  VirtualCanHub(const VirtualCanHub&) = delete;
  VirtualCanHub& operator=(const VirtualCanHub&) = delete;

  /// A new node on this bus; it sees frames sent after this call. `loss_seed` seeds the port's
  /// loss-injection RNG (deterministic tests). Set-up only: allocates.
  std::unique_ptr<VirtualCanBus> connect(std::string name, std::uint64_t loss_seed = 1);

  /// Every port's sends fail with bus_off and nothing is delivered while set.
  void set_bus_off(bool off) noexcept;
  bool bus_off() const noexcept { return bus_off_.load(std::memory_order_acquire); }
  /// Frames become visible `latency` after they were sent (hub clock).
  void set_latency(core::Nanoseconds latency) noexcept;

  const core::Clock& clock() const noexcept { return clock_; }
  std::uint64_t frames_sent() const noexcept { return head_.load(std::memory_order_acquire); }

 private:
  friend class VirtualCanBus;
  struct Slot {
    std::atomic<std::uint64_t> seq{0};  ///< 2*pos+1 while writing, 2*pos+2 when complete
    std::atomic<std::uint64_t> header{0};
    std::atomic<std::uint64_t> payload{0};
    std::atomic<std::int64_t> stamp_ns{0};
  };

  std::uint64_t publish(const CanFrame& frame, std::uint16_t sender) noexcept;

  const core::Clock& clock_;
  std::vector<Slot> slots_;
  std::uint64_t mask_;
  std::atomic<std::uint64_t> head_{0};
  std::atomic<bool> bus_off_{false};
  std::atomic<std::int64_t> latency_ns_{0};
  std::atomic<std::uint16_t> next_port_id_{1};
};

/// One node's port on a VirtualCanHub. Same interface and semantics as SocketCanBus.
///
/// send() and receive(.., 0) are real-time safe (no allocation, no lock). receive() with a
/// positive timeout sleeps in short steps until a frame is due or the timeout (wall time)
/// passes; only the thread that owns the port should call it.
class VirtualCanBus final : public CanBus {
 public:
  ~VirtualCanBus() override = default;

  SendStatus send(const CanFrame& frame) noexcept override;
  ReceiveStatus receive(CanFrame& out, core::Nanoseconds timeout) noexcept override;
  /// At most kMaxFilters filters. Call before the receiving thread starts.
  core::Status set_filters(std::span<const CanFilter> filters) override;
  BusState state() const noexcept override;
  CanBusStats stats() const noexcept override;
  std::string_view name() const noexcept override { return name_; }

  /// Fraction [0, 1] of frames addressed to this port that are lost (seeded, deterministic).
  void set_loss_rate(double rate) noexcept;
  /// This port alone is bus-off: its sends fail, it receives nothing.
  void set_bus_off(bool off) noexcept { port_bus_off_.store(off, std::memory_order_release); }
  /// The node is unplugged: its sends vanish (counted as tx_dropped), it hears nothing.
  void set_silent(bool silent) noexcept { silent_.store(silent, std::memory_order_release); }
  /// Drops everything not yet read (e.g. after a bus-off, so no stale frame is acted upon).
  /// Receiving thread only.
  void flush() noexcept;

  static constexpr std::size_t kMaxFilters = 16;

 private:
  friend class VirtualCanHub;
  VirtualCanBus(VirtualCanHub& hub, std::string name, std::uint16_t id, std::uint64_t seed);
  bool next_random_loss() noexcept;
  ReceiveStatus try_receive(CanFrame& out) noexcept;

  VirtualCanHub& hub_;
  std::string name_;
  std::uint16_t id_;
  std::uint64_t cursor_;             ///< receiver thread only
  std::uint64_t rng_;                ///< receiver thread only
  bool sender_saw_bus_off_ = false;  ///< sender thread only: counts bus-off transitions
  std::atomic<std::uint32_t> loss_threshold_{0};  ///< loss when (rng >> 32) < threshold
  std::atomic<bool> port_bus_off_{false};
  std::atomic<bool> silent_{false};
  std::array<CanFilter, kMaxFilters> filters_{};
  std::size_t filter_count_ = 0;
  struct Counters {
    std::atomic<std::uint64_t> rx_frames{0}, tx_frames{0}, rx_dropped{0}, tx_dropped{0}, enobufs{0},
        bus_off_events{0}, injected_losses{0};
  } counters_;
};

}  // namespace amr::hal
