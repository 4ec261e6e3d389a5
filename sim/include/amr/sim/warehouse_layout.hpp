#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "amr/core/grid.hpp"
#include "amr/core/pose.hpp"
#include "amr/core/region.hpp"
#include "amr/core/result.hpp"

namespace amr::sim {

/// The warehouse layouts `amr scenario generate` draws (docs/fleet-suite.md).
enum class LayoutKind {
  aisles,    ///< rack rows with cross aisles at both ends; robots cross the aisles
  loop,      ///< a one-way loop round a rack block, 90-degree lane corners, a keep-out cell
  junction,  ///< four arms meeting in a junction region; the hall is four-fold symmetric
  corridor,  ///< two halls joined by a 0.9-1.2 m corridor region
  mixed,     ///< one-way rack aisles, a keep-out cell and a corridor region to a side room
};

std::string_view to_string(LayoutKind kind) noexcept;
/// "aisles" ... "mixed"; nullopt for anything else.
std::optional<LayoutKind> parse_layout(std::string_view name) noexcept;

/// What a layout adds on top of its walls and racks. Unset = the layout's default; a feature
/// the layout cannot have (lanes in the junction) is an error naming it.
struct LayoutFeatures {
  std::optional<bool> lanes;        ///< one-way lanes (lane mask)
  std::optional<bool> keep_out;     ///< a keep-out cell (prohibition mask)
  std::optional<bool> regions;      ///< exclusive regions
  std::optional<bool> wait_points;  ///< regions carry wait points
};

/// A site: what the traffic server publishes, plus the places robots start from and work at.
struct Site {
  core::Grid<std::uint8_t> occupancy;                ///< 0 free, 254 occupied
  std::optional<core::Grid<std::uint8_t>> keep_out;  ///< 254 prohibited, else 0
  std::optional<core::Grid<std::uint16_t>> lanes;    ///< lane pixels, 65535 no lane
  std::vector<core::Region> regions;
  /// Parking places, one robot each: a robot starts at its home and ends its plan there [m, rad].
  std::vector<core::Pose2> homes;
  /// Work places robots visit on their way (disjoint from the homes) [m, rad].
  std::vector<core::Pose2> stations;
  /// Symmetric layouts pair robot i with home i and the station opposite it (stations[i]),
  /// so the scenario keeps the hall's symmetry; others draw homes and stations by seed.
  bool symmetric = false;
  double time_limit_s = 240.0;
};

/// Draws a layout. `seed` varies what a layout leaves open (the corridor's width); the same
/// kind, features and seed give the same site. Errors name the feature a layout cannot have.
core::Result<Site> build_layout(LayoutKind kind, const LayoutFeatures& features,
                                std::uint64_t seed);

}  // namespace amr::sim
