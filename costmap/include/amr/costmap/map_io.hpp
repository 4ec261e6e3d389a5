#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "amr/core/cost_values.hpp"
#include "amr/core/grid.hpp"
#include "amr/core/lane_rule.hpp"
#include "amr/core/result.hpp"

namespace amr::costmap {

/// How map_server turns pixel shades into occupancy (ROS map_server / Nav2 `mode`).
enum class MapMode { trinary, scale, raw };

/// The keys of a map_server YAML file. Units: m, rad.
struct MapMetadata {
  std::filesystem::path image;  ///< as written in the YAML (relative to the YAML's folder)
  double resolution_m = 0.05;   ///< [m / pixel]
  core::Pose2 origin{};         ///< [m, m, rad] pose of the lower-left pixel's outer corner
  bool negate = false;          ///< true: black is free, white is occupied
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  MapMode mode = MapMode::trinary;
};

/// A map_server map read exactly as Nav2's map_server + costmap_2d StaticLayer interpret it.
struct LoadedMap {
  MapMetadata metadata;
  /// Costs: occupied -> 254, free -> 0, unknown -> 255; in scale mode intermediate
  /// occupancies p in (0, 100) become floor(p / 100 * 254) (StaticLayer, trinary_costmap off);
  /// in raw mode the pixel value v in 0..100 is the occupancy, anything else unknown.
  core::Grid<std::uint8_t> costs;
  /// The image's grey value per cell (mean of the colour channels), row 0 = bottom image row.
  core::Grid<std::uint8_t> raw;
};

/// Parses a map_server YAML (image, resolution, origin, negate, occupied_thresh, free_thresh
/// required as in Nav2; mode optional, default trinary). Errors name the file and the key.
core::Result<MapMetadata> read_map_yaml(const std::filesystem::path& yaml_path);

/// Loads a static map or an 8-bit mask (PGM or PNG, 8- or 16-bit, grey or colour, with alpha).
core::Result<LoadedMap> load_map(const std::filesystem::path& yaml_path);

/// Loads a lane mask: the same YAML keys (thresholds and mode optional, ignored) naming a
/// single-channel 16-bit PNG whose pixels are directions in hundredths of a degree (0..35999)
/// or 65535 (no lane). An 8-bit image or out-of-range pixel values are errors.
core::Result<core::Grid<std::uint16_t>> load_lane_mask(const std::filesystem::path& yaml_path);

/// The image grey value map_saver writes for a cost: 254 free, 0 occupied, 205 unknown,
/// graded costs in between (inverse of trinary / scale reading with default thresholds).
std::uint8_t cost_to_pixel(std::uint8_t cost) noexcept;

/// Writes `pixels` (row 0 = bottom image row) as an 8-bit PGM or PNG (by `image`'s extension)
/// next to `yaml_path`, and the YAML with `metadata` (whose `image` names the file; a bare
/// name is placed in the YAML's folder).
core::Status write_map(const std::filesystem::path& yaml_path, const MapMetadata& metadata,
                       const core::Grid<std::uint8_t>& pixels);

/// Writes a lane mask: a 16-bit PNG plus its YAML (mode raw, thresholds informative only).
core::Status write_lane_mask(const std::filesystem::path& yaml_path, const MapMetadata& metadata,
                             const core::Grid<std::uint16_t>& lanes);

/// Geometry of a map image of `width` x `height` pixels with these metadata.
core::GridGeometry geometry_of(const MapMetadata& metadata, int width, int height) noexcept;

std::string to_string(MapMode mode);

}  // namespace amr::costmap
