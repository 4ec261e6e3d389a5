#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "amr/core/grid.hpp"
#include "amr/core/region.hpp"
#include "amr/core/result.hpp"

namespace amr::traffic {

/// How the server reads its files. Map and mask image loading belongs to the costmap's
/// map_io; the composition root plugs it in here. A loader left empty means "this build
/// cannot read that kind of file": configuring such a file is reported as an error.
struct MapSources {
  std::function<core::Result<core::Grid<std::uint8_t>>(const std::filesystem::path&)> grid8;
  std::function<core::Result<core::Grid<std::uint16_t>>(const std::filesystem::path&)> grid16;
  std::function<core::Result<std::vector<core::Region>>(const std::filesystem::path&)> regions;
};

/// The published version of one topic.
template <class T>
struct Published {
  T value{};
  std::uint32_t version = 0;  ///< 0 = never published
  std::filesystem::path path;
};

/// What the server distributes: static map, prohibition mask, lane mask, regions.
///
/// reload() reads every configured file; content that changed gets a new version and is
/// returned for publishing. A file that fails to load is reported and the previous version
/// stays published (the robots never see a half-broken set).
class MapDistribution {
 public:
  struct Paths {
    std::filesystem::path map, prohibition_mask, lane_mask, regions;
  };
  struct Changes {
    bool map = false, prohibition_mask = false, lane_mask = false, regions = false;
    std::vector<std::string> errors;  ///< one per file that failed, naming it
    bool any() const noexcept { return map || prohibition_mask || lane_mask || regions; }
  };

  MapDistribution(Paths paths, MapSources sources)
      : paths_(std::move(paths)), sources_(std::move(sources)) {}

  Changes reload();

  const Published<core::Grid<std::uint8_t>>& map() const noexcept { return map_; }
  const Published<core::Grid<std::uint8_t>>& prohibition_mask() const noexcept {
    return prohibition_;
  }
  const Published<core::Grid<std::uint16_t>>& lane_mask() const noexcept { return lane_; }
  const Published<std::vector<core::Region>>& regions() const noexcept { return regions_; }

 private:
  Paths paths_;
  MapSources sources_;
  Published<core::Grid<std::uint8_t>> map_;
  Published<core::Grid<std::uint8_t>> prohibition_;
  Published<core::Grid<std::uint16_t>> lane_;
  Published<std::vector<core::Region>> regions_;
};

/// Region lists compare equal when ids, hull vertices, margins and wait points are equal.
bool same_regions(const std::vector<core::Region>& a, const std::vector<core::Region>& b);

}  // namespace amr::traffic
