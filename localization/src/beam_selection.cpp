#include "amr/localization/beam_selection.hpp"

#include <algorithm>
#include <cmath>

#include "amr/core/pose.hpp"

namespace amr::localization {

BeamSelection::BeamSelection(int max_beams)
    : beams_(static_cast<std::size_t>(std::max(max_beams, 2))) {}

RangeWindow range_window(const LaserScan& scan, double laser_min_range_m,
                         double laser_max_range_m) noexcept {
  RangeWindow w{scan.range_min, scan.range_max};
  if (laser_min_range_m > 0.0) {
    w.min_m = std::max(w.min_m, laser_min_range_m);
  }
  if (laser_max_range_m > 0.0) {
    w.max_m = std::min(w.max_m, laser_max_range_m);
  }
  return w;
}

std::size_t BeamSelection::select(const LaserScan& scan, RangeWindow window,
                                  bool keep_max_range) noexcept {
  count_ = 0;
  const std::size_t n = scan.ranges.size();
  if (n == 0 || !(window.max_m > 0.0) || !(window.max_m > window.min_m)) {
    return 0;
  }
  const std::size_t wanted = std::min(n, beams_.size());
  const double step =
      wanted > 1 ? static_cast<double>(n - 1) / static_cast<double>(wanted - 1) : 0.0;
  const core::Pose2& mount = scan.sensor_pose;
  const double mc = std::cos(mount.yaw);
  const double ms = std::sin(mount.yaw);
  for (std::size_t k = 0; k < wanted; ++k) {
    const auto i =
        std::min(n - 1, static_cast<std::size_t>(std::lround(step * static_cast<double>(k))));
    double r = scan.ranges[i];
    const double bearing = scan.bearing(i);
    if (std::isnan(r) || !std::isfinite(bearing) || r < window.min_m) {
      continue;
    }
    const bool is_max = r >= window.max_m;  // +inf lands here too
    if (is_max) {
      if (!keep_max_range) {
        continue;
      }
      r = window.max_m;
    }
    const double sx = r * std::cos(bearing);
    const double sy = r * std::sin(bearing);
    Beam& b = beams_[count_++];
    b.range_m = r;
    b.bearing_rad = bearing;
    b.end_x_m = mount.x + mc * sx - ms * sy;
    b.end_y_m = mount.y + ms * sx + mc * sy;
    b.max_range = is_max;
    b.end_x = static_cast<float>(b.end_x_m);
    b.end_y = static_cast<float>(b.end_y_m);
  }
  return count_;
}

}  // namespace amr::localization
