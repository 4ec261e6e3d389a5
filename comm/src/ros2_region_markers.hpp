#pragma once
// The site's regions and their state as visualization_msgs/MarkerArray for rviz2
// (/traffic/regions). Pure functions; building a MarkerArray allocates (on region changes,
// never on the control loop).
#include <cstdint>
#include <string>
#include <vector>

#include "amr/core/region.hpp"
#include "amr/msg/ros2_msgs.h"
#include "amr/traffic/region_arbiter.hpp"

namespace amr::comm {

/// visualization_msgs/Marker types and actions used here (Marker.msg constants).
inline constexpr std::int32_t kMarkerLineStrip = 4;
inline constexpr std::int32_t kMarkerTextViewFacing = 9;
inline constexpr std::int32_t kMarkerAdd = 0;
inline constexpr std::int32_t kMarkerDeleteAll = 3;

/// Marker namespaces: one marker per region in each, id = the region's index in the list.
inline constexpr const char* kRegionsNs = "regions";
inline constexpr const char* kMarginsNs = "margins";
inline constexpr const char* kLabelsNs = "labels";

/// [m] outline width of a region, and of its margin (the inflation region).
inline constexpr double kRegionLineWidthM = 0.05;
inline constexpr double kMarginLineWidthM = 0.02;
/// [m] label text height.
inline constexpr double kLabelHeightM = 0.3;

/// How a region is drawn.
enum class RegionShade { free, held, lost, unconfirmed };

/// The shade of a region's state (nullptr: no state known yet = free). A holder restored
/// after a server restart is both unconfirmed and not alive: unconfirmed wins, otherwise
/// yellow would never show.
RegionShade region_shade(const traffic::RegionStatus* state) noexcept;
/// free green, held orange, lost red, unconfirmed yellow; opaque.
std_msgs::msg::dds_::ColorRGBA_ shade_colour(RegionShade shade) noexcept;
/// "<id>: free" or "<id>: <holder>", then " | queue: a, b" while robots wait.
std::string region_label(const std::string& region_id, const traffic::RegionStatus* state);
/// [m] the area centroid of a polygon (the vertex mean when degenerate; 0, 0 when empty).
core::Vec2 polygon_centroid(const std::vector<core::Vec2>& vertices) noexcept;

/// The whole picture, so a transient-local late joiner needs no history: a DELETEALL marker
/// first, then per region (index i) a closed LINE_STRIP of its hull (ns "regions", id i), a
/// thinner translucent one of the hull grown by its margin (ns "margins", id i; none for a
/// zero margin) and a TEXT_VIEW_FACING label at the centroid (ns "labels", id i). `states`
/// are matched to regions by id; states of unknown regions are ignored.
visualization_msgs::msg::dds_::MarkerArray_ region_markers(
    const std::vector<core::Region>& regions, const std::vector<traffic::RegionStatus>& states,
    const std::string& frame_id);

}  // namespace amr::comm
