#pragma once

#include <cstdint>
#include <vector>

#include "amr/costmap/layer.hpp"

namespace amr::costmap {

/// Nav2's inflation: around every lethal cell of the layers below it, cost(d) = 254 at the
/// cell itself, 253 for d <= inscribed radius, else 252 * exp(-cost_scaling_factor *
/// (d - inscribed)) out to `inflation_radius_m` (d = distance between cell centres [m]).
/// Incremental: only the union of the lower layers' bounds, grown by the inflation radius, is
/// recomputed (lethal sources are taken from that area grown once more).
class InflationLayer final : public Layer {
 public:
  InflationLayer(double inflation_radius_m, double cost_scaling_factor, double inscribed_radius_m);

  /// The cost Nav2 gives a cell `distance_m` from the nearest lethal cell.
  std::uint8_t cost_at(double distance_m) const noexcept;
  int radius_cells() const noexcept { return radius_cells_; }

  void resize(const core::GridGeometry& window) override;
  void on_scrolled(std::span<const CellWindow> exposed) override;
  void update_bounds(const UpdateContext& ctx, CellWindow& bounds) override;
  void update_costs(const UpdateContext& ctx, const CellWindow& window) override;

 private:
  struct KernelRow {
    int dy = 0;
    int dx0 = 0;  ///< first column offset
    std::vector<std::uint8_t> costs;
  };
  void build_kernel(double resolution_m);

  double inflation_radius_m_;
  double cost_scaling_factor_;
  double inscribed_radius_m_;
  double kernel_resolution_m_ = 0.0;
  int radius_cells_ = 0;
  std::vector<KernelRow> kernel_;
  std::vector<std::uint8_t> sources_;  ///< scratch: max of the layers below over the area
  std::vector<std::uint8_t> out_;      ///< scratch: inflated costs over the area
};

}  // namespace amr::costmap
