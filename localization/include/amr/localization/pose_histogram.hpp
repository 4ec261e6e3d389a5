#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "amr/core/angles.hpp"
#include "amr/core/pose.hpp"

namespace amr::localization {

/// Bin size of the pose histogram (KLD sampling and clustering), nav2_amcl's kd-tree cells.
struct HistogramBins {
  double xy_m = 0.5;                        ///< [m]
  double yaw_rad = core::deg_to_rad(10.0);  ///< [rad]; 2 pi / yaw_rad is rounded to bins
};

/// The sparse set of occupied pose bins: an open-addressing hash table sized once for
/// `max_entries` distinct bins, cleared in O(1) by a generation stamp. insert() and
/// label_clusters() are allocation-free (real-time safe).
class PoseHistogram {
 public:
  static constexpr std::uint32_t kNone = 0xFFFFFFFFU;

  explicit PoseHistogram(std::size_t max_entries, HistogramBins bins = {});

  void clear() noexcept;
  /// The slot of the bin holding `pose`, inserted if new; kNone if the table is full.
  std::uint32_t insert(const core::Pose2& pose) noexcept;
  /// Distinct bins since clear().
  std::size_t bin_count() const noexcept { return used_count_; }

  /// Groups occupied bins into clusters of face/edge/corner neighbours (26-neighbourhood in
  /// x, y, yaw; yaw wraps). Returns the cluster count; cluster ids are 0..count-1.
  std::size_t label_clusters() noexcept;
  /// Cluster id of a slot returned by insert(), after label_clusters().
  std::uint32_t cluster_of(std::uint32_t slot) const noexcept { return slots_[slot].label; }

 private:
  struct BinIndex {
    std::int64_t x;
    std::int64_t y;
    std::int64_t yaw;
  };
  BinIndex bin_of(const core::Pose2& pose) const noexcept;
  static std::uint64_t pack(const BinIndex& b) noexcept;
  BinIndex unpack(std::uint64_t key) const noexcept;
  std::uint32_t find(std::uint64_t key) const noexcept;
  std::uint32_t home_slot(std::uint64_t key) const noexcept;

  HistogramBins bins_;
  std::int64_t yaw_bins_ = 36;
  std::uint32_t mask_ = 0;
  std::uint32_t generation_ = 1;
  struct Slot {
    std::uint64_t key = 0;
    std::uint32_t stamp = 0;  ///< occupied when equal to generation_
    std::uint32_t label = kNone;
  };
  std::vector<Slot> slots_;           ///< one cache line holds four, probing touches one
  std::vector<std::uint32_t> used_;   ///< occupied slots, in insertion order
  std::vector<std::uint32_t> stack_;  ///< flood-fill scratch
  std::size_t used_count_ = 0;
};

/// KLD-sampling bound (Fox 2003; nav2_amcl pf_resample_limit): the number of particles needed
/// so that, with `bins` occupied histogram bins, the KL divergence between the sample-based
/// and the true posterior stays below `pf_err` with confidence quantile `pf_z`, clamped to
/// [min_particles, max_particles]. nav2 passes pf_z (0.99) straight in as the normal quantile;
/// we do the same so a Nav2 tuning keeps its particle counts. One bin needs min_particles
/// (nav2 jumps to max_particles there, which keeps a converged filter at its largest).
int kld_sample_limit(std::size_t bins, double pf_err, double pf_z, int min_particles,
                     int max_particles) noexcept;

}  // namespace amr::localization
