#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "amr/costmap/layer.hpp"

namespace amr::costmap {

/// Nav2's inflation: around every lethal cell of the body_obstacle() layers (static,
/// obstacle, prohibition; LayeredCostmap updates this layer after them whatever the listed
/// order, so a keep-out is inflated like a wall and the planned footprint never overlaps it),
/// cost(d) = 254 at the
/// cell itself, 253 for d <= inscribed radius, else 252 * exp(-cost_scaling_factor *
/// (d - inscribed)) out to `inflation_radius_m` (d = distance between cell centres [m]).
///
/// Incremental: the layer remembers which window cells were lethal sources when it last
/// inflated. Each update it compares them with the layers below over their changed bounds and
/// re-inflates only the changed sources' box grown by the radius. When the rolling window
/// moves it inflates the strips that came in, stamps the kernels of the lethal cells they
/// brought onto the overlap (it only gains sources there), and, when lethal cells scrolled
/// out, re-inflates the band they reached on the trailing side. The result equals inflating
/// the whole window afresh (test_costmap_layered).
class InflationLayer final : public Layer {
 public:
  InflationLayer(double inflation_radius_m, double cost_scaling_factor, double inscribed_radius_m);

  /// The cost Nav2 gives a cell `distance_m` from the nearest lethal cell.
  std::uint8_t cost_at(double distance_m) const noexcept;
  int radius_cells() const noexcept { return radius_cells_; }

  /// Baseline for benchmarks and tests: re-inflate the whole window whenever anything below
  /// changed or the window moved (what a non-incremental layer does). Off by default.
  void set_full_recompute(bool full) noexcept { full_recompute_ = full; }
  /// Window cells re-inflated or stamped on by the last update_costs() (overlaps count twice).
  std::size_t last_inflated_cells() const noexcept { return last_inflated_cells_; }

  void resize(const core::GridGeometry& window) override;
  void on_scrolled(std::span<const CellWindow> exposed) override;
  bool reads_body_obstacles() const noexcept override { return true; }
  void update_bounds(const UpdateContext& ctx, CellWindow& bounds) override;
  void update_costs(const UpdateContext& ctx, const CellWindow& window) override;

 private:
  struct KernelRow {
    int dy = 0;
    int dx0 = 0;  ///< first column offset
    std::vector<std::uint8_t> costs;
  };
  static constexpr std::size_t kMaxPending = 2;  ///< exposed strips per move (x and y)

  void build_kernel(double resolution_m);
  /// Recomputes the inflated costs over `d` exactly from the layers below.
  void inflate(const UpdateContext& ctx, const CellWindow& d);
  /// Stamps the kernel of every remembered lethal source in `w` onto the grid with max.
  void stamp_sources_in(const CellWindow& w);
  /// Refreshes the remembered sources over `w`; returns the box of the cells that changed.
  CellWindow refresh_sources(const UpdateContext& ctx, const CellWindow& w);
  /// The box of remembered lethal sources in `w`.
  CellWindow remembered_sources_in(const CellWindow& w) const noexcept;

  double inflation_radius_m_;
  double cost_scaling_factor_;
  double inscribed_radius_m_;
  double kernel_resolution_m_ = 0.0;
  int radius_cells_ = 0;
  bool full_recompute_ = false;
  bool full_pending_ = true;
  std::vector<KernelRow> kernel_;
  std::vector<std::uint8_t> sources_;  ///< scratch: max of the layers below over the area
  std::vector<std::uint8_t> out_;      ///< scratch: inflated costs over the area
  std::vector<std::uint8_t> row_;      ///< scratch: one window row of source costs
  /// 1 where the layers below were lethal at the last inflation; indexed like grid_'s storage,
  /// so it scrolls with the ring for free.
  std::vector<std::uint8_t> lethal_;
  CellWindow below_bounds_{};  ///< changed bounds of the layers below (this update)
  std::array<CellWindow, kMaxPending> strips_{};    ///< exposed by the last move(s)
  std::array<CellWindow, kMaxPending> departed_{};  ///< bands lethal cells that left reached
  std::size_t strip_count_ = 0;
  std::size_t departed_count_ = 0;
  std::size_t last_inflated_cells_ = 0;
};

}  // namespace amr::costmap
