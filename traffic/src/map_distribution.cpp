#include "amr/traffic/map_distribution.hpp"

namespace amr::traffic {
namespace {

template <class T>
bool same_grid(const core::Grid<T>& a, const core::Grid<T>& b) {
  return a.geometry().same_as(b.geometry()) && a.cells() == b.cells();
}

template <class T, class Loader, class Same>
void reload_one(const std::filesystem::path& path, const Loader& loader, const char* what,
                Published<T>& slot, bool& changed, std::vector<std::string>& errors,
                const Same& same) {
  if (path.empty()) {
    return;
  }
  if (!loader) {
    errors.push_back(path.string() + ": " + what +
                     ": this build has no loader for it (the costmap map_io is not linked)");
    return;
  }
  auto loaded = loader(path);
  if (!loaded) {
    errors.push_back(path.string() + ": " + what + ": " + loaded.error().message + " (version " +
                     std::to_string(slot.version) + " stays published)");
    return;
  }
  if (slot.version > 0 && slot.path == path && same(slot.value, *loaded)) {
    return;
  }
  slot.value = std::move(*loaded);
  slot.path = path;
  ++slot.version;
  changed = true;
}

}  // namespace

bool same_regions(const std::vector<core::Region>& a, const std::vector<core::Region>& b) {
  if (a.size() != b.size()) {
    return false;
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].id != b[i].id || a[i].margin_m != b[i].margin_m ||
        a[i].hull.vertices() != b[i].hull.vertices() || a[i].wait_points != b[i].wait_points) {
      return false;
    }
  }
  return true;
}

MapDistribution::Changes MapDistribution::reload() {
  Changes c;
  reload_one(paths_.map, sources_.grid8, "map", map_, c.map, c.errors, same_grid<std::uint8_t>);
  reload_one(paths_.prohibition_mask, sources_.grid8, "prohibition_mask", prohibition_,
             c.prohibition_mask, c.errors, same_grid<std::uint8_t>);
  reload_one(paths_.lane_mask, sources_.grid16, "lane_mask", lane_, c.lane_mask, c.errors,
             same_grid<std::uint16_t>);
  reload_one(paths_.regions, sources_.regions, "regions", regions_, c.regions, c.errors,
             same_regions);
  return c;
}

}  // namespace amr::traffic
