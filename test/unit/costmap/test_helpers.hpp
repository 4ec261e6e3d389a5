#pragma once

#include <cstdint>

#include "amr/costmap/layered_costmap.hpp"

namespace amr::costmap::testing {

inline core::GridGeometry geometry(int w, int h, double res = 0.1, core::Pose2 origin = {}) {
  core::GridGeometry g;
  g.width = w;
  g.height = h;
  g.resolution_m = res;
  g.origin = origin;
  return g;
}

/// The newest master cost at window cell (x, y).
inline std::uint8_t master_at(LayeredCostmap& m, int x, int y) {
  const SnapshotHandle s = m.acquire();
  return s->costs().at({x, y});
}

inline core::Nanoseconds ms(long long v) {
  return std::chrono::milliseconds(v);
}

}  // namespace amr::costmap::testing
