#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "amr/core/grid.hpp"
#include "amr/core/pose.hpp"
#include "amr/core/region.hpp"
#include "amr/costmap/inputs.hpp"

namespace amr::costmap {

/// A costmap as a picture for people, RGB top row first (what `amr costmap render --color`
/// and the simulator's costmap snapshots show): cost as grey (lethal black), unknown blue-grey,
/// lane cells tinted by direction (hue = angle), region outlines green when held by this robot
/// and red when not, the robot as a blue heading tick. `lanes` may be empty.
std::vector<std::uint8_t> costmap_picture(const core::Grid<std::uint8_t>& costs,
                                          const core::Grid<std::uint16_t>& lanes,
                                          const std::vector<core::Region>& regions,
                                          const GrantState& grants, const core::Pose2& pose,
                                          double radius_m);

/// A lane direction [deg] as a saturated colour.
std::array<std::uint8_t, 3> hue(double deg);

}  // namespace amr::costmap
