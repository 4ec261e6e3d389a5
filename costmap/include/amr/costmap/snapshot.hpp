#pragma once

#include <array>
#include <atomic>
#include <cstdint>

#include "amr/core/clock.hpp"
#include "amr/core/grid.hpp"

namespace amr::costmap {

/// One published master costmap: immutable while any reader holds it.
class CostmapSnapshot {
 public:
  /// The master costs (the planner reads exactly this), in the master's geometry.
  const core::Grid<std::uint8_t>& costs() const noexcept { return costs_; }
  /// The maximum of every layer except the heading-dependent ones (the lane filter): what a
  /// planner that applies the lane rule along each trajectory's direction reads. The master
  /// itself when no such layer is enabled.
  const core::Grid<std::uint8_t>& heading_free_costs() const noexcept {
    return has_heading_free_ ? heading_free_ : costs_;
  }
  /// 1 for the first composition, +1 for each later one; 0 = nothing published yet.
  std::uint64_t version() const noexcept { return version_; }
  /// Stamp of the newest input (pose, scan, mask, grant, ...) contained in these costs.
  core::Nanoseconds newest_input() const noexcept { return newest_input_; }

 private:
  friend class SnapshotBuffer;
  friend class LayeredCostmap;
  core::Grid<std::uint8_t> costs_;
  core::Grid<std::uint8_t> heading_free_;
  bool has_heading_free_ = false;
  std::uint64_t version_ = 0;
  core::Nanoseconds newest_input_{0};
};

class SnapshotBuffer;

/// A reader's hold on a snapshot; the writer never touches it until released. Move-only.
class SnapshotHandle {
 public:
  SnapshotHandle() = default;
  SnapshotHandle(SnapshotHandle&& o) noexcept : owner_(o.owner_), slot_(o.slot_) {
    o.owner_ = nullptr;
  }
  SnapshotHandle& operator=(SnapshotHandle&& o) noexcept;
  SnapshotHandle(const SnapshotHandle&) = delete;
  SnapshotHandle& operator=(const SnapshotHandle&) = delete;
  ~SnapshotHandle() { release(); }

  explicit operator bool() const noexcept { return owner_ != nullptr; }
  const CostmapSnapshot& operator*() const noexcept;
  const CostmapSnapshot* operator->() const noexcept { return &**this; }
  void release() noexcept;

 private:
  friend class SnapshotBuffer;
  SnapshotHandle(SnapshotBuffer* owner, std::uint32_t slot) : owner_(owner), slot_(slot) {}
  SnapshotBuffer* owner_ = nullptr;
  std::uint32_t slot_ = 0;
};

/// Publishes master snapshots from one writer (the compose thread) to any number of readers.
///
/// Lock-free and wait-free for the writer: readers pin a slot with a reference count and
/// re-check that it is still the newest; the writer only ever fills a slot that is neither the
/// newest nor pinned (with kSlots = 4 there is always one while at most two readers hold a
/// snapshot each; otherwise that composition is kept for the next publish). No allocation.
class SnapshotBuffer {
 public:
  static constexpr std::uint32_t kSlots = 4;

  /// Start-up: every slot gets a grid of `geometry` (allocates), and a heading-free grid
  /// too when `heading_free`.
  void reset(const core::GridGeometry& geometry, bool heading_free = false);

  /// Reader side, any thread: the newest snapshot (version 0 before the first publish).
  SnapshotHandle acquire() noexcept;
  /// Version of the newest published snapshot (cheap poll for "anything new?").
  std::uint64_t latest_version() const noexcept {
    return versions_[latest_.load(std::memory_order_acquire)].load(std::memory_order_acquire);
  }

  /// Writer side: a free slot to fill (nullptr when every other slot is pinned).
  CostmapSnapshot* begin_write() noexcept;
  /// Writer side: makes the slot from begin_write() the newest.
  void publish() noexcept;
  /// Writer side: the newest published slot.
  const CostmapSnapshot& latest_for_writer() const noexcept { return slots_[latest_writer_]; }

 private:
  friend class SnapshotHandle;
  std::array<CostmapSnapshot, kSlots> slots_{};
  std::array<std::atomic<std::uint32_t>, kSlots> readers_{};
  std::array<std::atomic<std::uint64_t>, kSlots> versions_{};
  std::atomic<std::uint32_t> latest_{0};
  std::uint32_t latest_writer_ = 0;  ///< writer's copy of latest_
  std::uint32_t writing_ = kSlots;   ///< slot being filled, kSlots = none
};

}  // namespace amr::costmap
