#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "amr/core/angles.hpp"
#include "amr/core/grid.hpp"
#include "amr/core/result.hpp"

namespace amr::costmap {

/// Sets every cell whose centre lies inside the simple polygon `outline` (even-odd rule, so
/// non-convex keep-out zones work) to `value`.
template <class T>
void fill_polygon(core::Grid<T>& grid, std::span<const core::Vec2> outline, T value);

/// Lane cells within `width_m / 2` of a polyline get the direction of their nearest segment
/// (hundredths of a degree, counter-clockwise from +x, 0..35999).
void draw_lane_polyline(core::Grid<std::uint16_t>& lanes, std::span<const core::Vec2> points,
                        double width_m);

/// A lane direction [rad] as a lane pixel (0..35999).
std::uint16_t lane_pixel_of(double direction_rad) noexcept;

/// Renders a mask spec (see docs/costmap.md, `amr mask`) and writes the requested outputs:
/// the prohibition mask (8-bit PGM/PNG + map_server YAML, prohibited = black) and the lane
/// mask (16-bit PNG + YAML). Errors name the spec file and the key.
struct MaskOutputs {
  std::filesystem::path prohibition_yaml;  ///< empty: not written
  std::filesystem::path lane_yaml;         ///< empty: not written
};
core::Status render_mask_spec(const std::filesystem::path& spec, const MaskOutputs& outputs);

/// Writes a grid as an 8-bit grey image (PGM or PNG by extension), image row 0 = grid top row.
core::Status write_grey_image(const std::filesystem::path& file, const core::Grid<std::uint8_t>& g);
/// Writes an RGB picture given top row first, 3 bytes per pixel.
core::Status write_rgb_image(const std::filesystem::path& file, int width, int height,
                             const std::vector<std::uint8_t>& rgb_top_down);

}  // namespace amr::costmap
