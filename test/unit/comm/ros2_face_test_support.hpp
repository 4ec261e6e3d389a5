#pragma once
// Shared by test_ros2_site_face.cpp (converters) and test_ros2_site_face_dds.cpp (Fast DDS):
// a small site's regions and marker look-ups.
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "amr/core/region.hpp"
#include "amr/msg/ros2_msgs.h"

namespace amr::comm::testing {

using MarkerArray = visualization_msgs::msg::dds_::MarkerArray_;
using Marker = visualization_msgs::msg::dds_::Marker_;

inline core::Region region(const std::string& id, std::vector<core::Vec2> points, double margin) {
  auto hull = core::ConvexPolygon::from_points(points);
  EXPECT_TRUE(hull.ok());
  return core::Region{id, *hull, margin, {}};
}

inline std::vector<core::Region> site_regions() {
  return {region("gate", {{0, 0}, {2, 0}, {2, 1}, {0, 1}}, 0.5),
          region("dock", {{5, 5}, {6, 5}, {6, 6}}, 0.0),
          region("cross", {{-2, -2}, {-1, -2}, {-1, -1}, {-2, -1}}, 0.3),
          region("lift", {{10, 0}, {11, 0}, {11, 1}, {10, 1}}, 0.3)};
}

inline const Marker* find(const MarkerArray& a, const std::string& ns, std::int32_t id) {
  for (const auto& m : a.markers()) {
    if (m.ns() == ns && m.id() == id) {
      return &m;
    }
  }
  return nullptr;
}

inline bool same_colour(const std_msgs::msg::dds_::ColorRGBA_& a,
                        const std_msgs::msg::dds_::ColorRGBA_& b) {
  return a.r() == b.r() && a.g() == b.g() && a.b() == b.b();
}

}  // namespace amr::comm::testing
