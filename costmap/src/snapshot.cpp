#include "amr/costmap/snapshot.hpp"

namespace amr::costmap {

SnapshotHandle& SnapshotHandle::operator=(SnapshotHandle&& o) noexcept {
  if (this != &o) {
    release();
    owner_ = o.owner_;
    slot_ = o.slot_;
    o.owner_ = nullptr;
  }
  return *this;
}

const CostmapSnapshot& SnapshotHandle::operator*() const noexcept {
  return owner_->slots_[slot_];
}

void SnapshotHandle::release() noexcept {
  if (owner_ != nullptr) {
    owner_->readers_[slot_].fetch_sub(1, std::memory_order_release);
    owner_ = nullptr;
  }
}

void SnapshotBuffer::reset(const core::GridGeometry& geometry, bool heading_free) {
  for (auto& s : slots_) {
    s.costs_ = core::Grid<std::uint8_t>(geometry, 0);
    s.heading_free_ =
        heading_free ? core::Grid<std::uint8_t>(geometry, 0) : core::Grid<std::uint8_t>();
    s.has_heading_free_ = heading_free;
    s.version_ = 0;
    s.newest_input_ = core::Nanoseconds{0};
  }
  for (auto& v : versions_) {
    v.store(0, std::memory_order_relaxed);
  }
  latest_.store(0, std::memory_order_seq_cst);
  latest_writer_ = 0;
  writing_ = kSlots;
}

SnapshotHandle SnapshotBuffer::acquire() noexcept {
  while (true) {
    const std::uint32_t slot = latest_.load(std::memory_order_seq_cst);
    readers_[slot].fetch_add(1, std::memory_order_seq_cst);
    // Pinned before the writer could pick it (it only picks non-latest, unpinned slots; both
    // sides use sequentially consistent operations, so one of them sees the other).
    if (latest_.load(std::memory_order_seq_cst) == slot) {
      return SnapshotHandle(this, slot);
    }
    readers_[slot].fetch_sub(1, std::memory_order_release);
  }
}

CostmapSnapshot* SnapshotBuffer::begin_write() noexcept {
  for (std::uint32_t i = 0; i < kSlots; ++i) {
    if (i != latest_writer_ && readers_[i].load(std::memory_order_seq_cst) == 0) {
      writing_ = i;
      return &slots_[i];
    }
  }
  writing_ = kSlots;
  return nullptr;
}

void SnapshotBuffer::publish() noexcept {
  if (writing_ >= kSlots) {
    return;
  }
  versions_[writing_].store(slots_[writing_].version_, std::memory_order_release);
  latest_.store(writing_, std::memory_order_seq_cst);
  latest_writer_ = writing_;
  writing_ = kSlots;
}

}  // namespace amr::costmap
