#pragma once

#include <filesystem>
#include <vector>

#include "amr/core/region.hpp"
#include "amr/core/seqlock.hpp"
#include "amr/costmap/layer.hpp"

namespace amr::costmap {

/// The paper's region filter: every exclusive region (its convex hull) is lethal unless this
/// robot holds its ticket; a region held by this robot costs nothing. The grant state comes
/// from the traffic server through set_grants(). A region held by another robot is lethal like
/// any region not granted to this robot (held_by_others is kept for pictures and checks).
class RegionLayer final : public Layer {
 public:
  RegionLayer() : Layer("region") {}

  /// Input port (one writer thread): the region list. Fails for an empty or duplicate id, a
  /// negative or non-finite margin, or a degenerate hull (area ~ 0); the previous list stays.
  core::Status set_regions(std::vector<core::Region> regions, core::Nanoseconds stamp);
  /// Loads a region file (config::load_regions_file) and sets it; a bad file (fewer than 3
  /// distinct vertices, collinear vertices, ...) is an error and the previous list stays.
  core::Status load_regions(const std::filesystem::path& file, double default_margin_m,
                            core::Nanoseconds stamp);
  /// Input port (one writer thread): which regions this robot and the others hold.
  core::Status set_grants(GrantState grants);

  void update_bounds(const UpdateContext& ctx, CellWindow& bounds) override;
  void update_costs(const UpdateContext& ctx, const CellWindow& window) override;

 private:
  struct Regions {
    std::vector<core::Region> list;
    core::Nanoseconds stamp{0};
  };
  bool held_by_me(const std::string& id) const noexcept;

  core::TripleBuffer<Regions> regions_;
  core::TripleBuffer<GrantState> grants_;
  core::GridGeometry last_window_{};
};

}  // namespace amr::costmap
