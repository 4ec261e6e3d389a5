#include "amr/localization/pose_histogram.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#include "detail/fast_angle.hpp"

namespace amr::localization {
namespace {

constexpr std::int64_t kXyOffset = std::int64_t{1} << 26;  // 2^27 bins of range per axis
constexpr std::uint64_t kXyMask = (std::uint64_t{1} << 27U) - 1U;

std::uint64_t mix(std::uint64_t z) noexcept {
  z = (z ^ (z >> 30U)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27U)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31U);
}

}  // namespace

PoseHistogram::PoseHistogram(std::size_t max_entries, HistogramBins bins) : bins_(bins) {
  yaw_bins_ = std::max<std::int64_t>(1, std::llround(core::kTwoPi / bins_.yaw_rad));
  bins_.yaw_rad = core::kTwoPi / static_cast<double>(yaw_bins_);
  const std::size_t capacity = std::bit_ceil(std::max<std::size_t>(16, 2 * max_entries + 2));
  mask_ = static_cast<std::uint32_t>(capacity - 1);
  slots_.assign(capacity, Slot{});
  used_.assign(capacity, 0);
  stack_.assign(capacity, 0);
}

void PoseHistogram::clear() noexcept {
  ++generation_;
  if (generation_ == 0) {  // wrapped after 2^32 clears: stamps could alias
    std::fill(slots_.begin(), slots_.end(), Slot{});
    generation_ = 1;
  }
  used_count_ = 0;
}

PoseHistogram::BinIndex PoseHistogram::bin_of(const core::Pose2& pose) const noexcept {
  const auto clamp_xy = [](double v) {
    return std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor(v)), -kXyOffset + 1,
                                    kXyOffset - 2);
  };
  const double yaw = detail::wrap_angle(pose.yaw) + core::kPi;  // (0, 2 pi]
  std::int64_t iyaw = static_cast<std::int64_t>(std::floor(yaw / bins_.yaw_rad)) % yaw_bins_;
  if (iyaw < 0) {
    iyaw += yaw_bins_;
  }
  return {clamp_xy(pose.x / bins_.xy_m), clamp_xy(pose.y / bins_.xy_m), iyaw};
}

std::uint64_t PoseHistogram::pack(const BinIndex& b) noexcept {
  const auto ux = static_cast<std::uint64_t>(b.x + kXyOffset) & kXyMask;
  const auto uy = static_cast<std::uint64_t>(b.y + kXyOffset) & kXyMask;
  return (ux << 37U) | (uy << 10U) | static_cast<std::uint64_t>(b.yaw);
}

PoseHistogram::BinIndex PoseHistogram::unpack(std::uint64_t key) const noexcept {
  return {static_cast<std::int64_t>((key >> 37U) & kXyMask) - kXyOffset,
          static_cast<std::int64_t>((key >> 10U) & kXyMask) - kXyOffset,
          static_cast<std::int64_t>(key & 0x3FFU)};
}

std::uint32_t PoseHistogram::home_slot(std::uint64_t key) const noexcept {
  return static_cast<std::uint32_t>(mix(key)) & mask_;
}

std::uint32_t PoseHistogram::find(std::uint64_t key) const noexcept {
  for (std::uint32_t slot = home_slot(key);; slot = (slot + 1) & mask_) {
    const Slot& s = slots_[slot];
    if (s.stamp != generation_) {
      return kNone;
    }
    if (s.key == key) {
      return slot;
    }
  }
}

std::uint32_t PoseHistogram::insert(const core::Pose2& pose) noexcept {
  const std::uint64_t key = pack(bin_of(pose));
  for (std::uint32_t slot = home_slot(key);; slot = (slot + 1) & mask_) {
    Slot& s = slots_[slot];
    if (s.stamp != generation_) {
      if (used_count_ + 1 >= slots_.size()) {
        return kNone;  // keep one slot empty so find() terminates
      }
      s = Slot{key, generation_, kNone};
      used_[used_count_++] = slot;
      return slot;
    }
    if (s.key == key) {
      return slot;
    }
  }
}

std::size_t PoseHistogram::label_clusters() noexcept {
  for (std::size_t i = 0; i < used_count_; ++i) {
    slots_[used_[i]].label = kNone;
  }
  std::uint32_t clusters = 0;
  for (std::size_t i = 0; i < used_count_; ++i) {
    const std::uint32_t seed = used_[i];
    if (slots_[seed].label != kNone) {
      continue;
    }
    slots_[seed].label = clusters;
    std::size_t top = 0;
    stack_[top++] = seed;
    while (top > 0) {
      const BinIndex b = unpack(slots_[stack_[--top]].key);
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        for (std::int64_t dy = -1; dy <= 1; ++dy) {
          for (std::int64_t dyaw = -1; dyaw <= 1; ++dyaw) {
            if (dx == 0 && dy == 0 && dyaw == 0) {
              continue;
            }
            const BinIndex n{b.x + dx, b.y + dy, (b.yaw + dyaw + yaw_bins_) % yaw_bins_};
            const std::uint32_t slot = find(pack(n));
            if (slot != kNone && slots_[slot].label == kNone) {
              slots_[slot].label = clusters;
              stack_[top++] = slot;  // each slot is pushed once: top < used_count_
            }
          }
        }
      }
    }
    ++clusters;
  }
  return clusters;
}

int kld_sample_limit(std::size_t bins, double pf_err, double pf_z, int min_particles,
                     int max_particles) noexcept {
  if (bins <= 1) {
    return min_particles;
  }
  const double k = static_cast<double>(bins) - 1.0;
  const double b = 2.0 / (9.0 * k);
  const double x = 1.0 - b + std::sqrt(b) * pf_z;
  const double n = std::ceil(k / (2.0 * pf_err) * x * x * x);
  if (!(n < static_cast<double>(max_particles))) {
    return max_particles;
  }
  return std::max(min_particles, static_cast<int>(n));
}

}  // namespace amr::localization
