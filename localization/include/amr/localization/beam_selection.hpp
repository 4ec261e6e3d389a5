#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "amr/localization/laser_scan.hpp"

namespace amr::localization {

/// One beam kept for the sensor update.
struct Beam {
  double range_m = 0.0;      ///< [m] measured range (range_max for a max-range reading)
  double bearing_rad = 0.0;  ///< [rad] in the sensor frame
  double end_x_m = 0.0;      ///< [m] the beam's end point in the robot base frame
  double end_y_m = 0.0;      ///< [m]
  bool max_range = false;    ///< no return (inf or >= range_max)
  float end_x = 0.0F;        ///< end_x_m in single precision, for the likelihood-field loop
  float end_y = 0.0F;
};

/// The usable range window of a scan after the config's laser_min_range / laser_max_range.
struct RangeWindow {
  double min_m = 0.0;
  double max_m = 0.0;
};

/// Picks at most `max_beams` evenly spaced beams of a scan (nav2_amcl's step
/// (count - 1) / (max_beams - 1)), drops unusable ones and precomputes their end points.
/// Storage is sized once at construction; select() never allocates.
class BeamSelection {
 public:
  explicit BeamSelection(int max_beams);

  /// NaN, ranges below the window and non-finite bearings are always dropped; max-range
  /// readings (inf, >= window max) are kept flagged only when `keep_max_range` (beam model).
  /// Returns how many beams were kept.
  std::size_t select(const LaserScan& scan, RangeWindow window, bool keep_max_range) noexcept;

  std::span<const Beam> beams() const noexcept { return {beams_.data(), count_}; }

  /// Removes the kept beams for which `drop(beam)` is true, keeping the order; returns how
  /// many went. No allocation.
  template <class Drop>
  std::size_t erase_if(Drop&& drop) noexcept {
    std::size_t kept = 0;
    for (std::size_t i = 0; i < count_; ++i) {
      if (!drop(static_cast<const Beam&>(beams_[i]))) {
        beams_[kept++] = beams_[i];
      }
    }
    const std::size_t removed = count_ - kept;
    count_ = kept;
    return removed;
  }

 private:
  std::vector<Beam> beams_;
  std::size_t count_ = 0;
};

/// The scan's window narrowed by the config (values <= 0 mean "use the scan's", as in nav2).
RangeWindow range_window(const LaserScan& scan, double laser_min_range_m,
                         double laser_max_range_m) noexcept;

}  // namespace amr::localization
