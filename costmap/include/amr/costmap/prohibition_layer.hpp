#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "amr/core/seqlock.hpp"
#include "amr/costmap/layer.hpp"

namespace amr::costmap {

/// The paper's prohibition filter: cells marked occupied in the mask (map_server costs of the
/// mask image, or polygons rasterised by mask_render) cost `cost` (254 by default: forbidden;
/// lower: a robot may cross to escape). Graded mask cells cost min(mask, cost); unknown mask
/// cells cost nothing (Nav2 keepout filter).
///
/// Escape: when the robot's centre lies on a prohibited cell, the connected prohibited area
/// around it (4-neighbourhood, inside the window) costs `escape_cost` (< 253) instead, so the
/// planners can drive it out along the shortest way; it returns to `cost` once the robot is out.
class ProhibitionLayer final : public Layer {
 public:
  static constexpr std::uint8_t kDefaultEscapeCost = core::kInscribedCost - 1;

  explicit ProhibitionLayer(std::uint8_t cost, std::uint8_t escape_cost = kDefaultEscapeCost)
      : Layer("prohibition"), cost_(cost), escape_cost_(std::min(escape_cost, cost)) {}

  /// Start-up / any time before set_mask(): masks must match this map geometry (size,
  /// resolution, origin). Without one, any valid geometry is accepted.
  void set_reference_geometry(const core::GridGeometry& map) { reference_ = map; }

  /// Input port (one writer thread): mask costs (0 free, 254 prohibited, 255 unknown). Fails
  /// when its geometry does not match the reference map; the previous mask stays in force.
  core::Status set_mask(core::Grid<std::uint8_t> mask, core::Nanoseconds stamp);

  void resize(const core::GridGeometry& window) override;
  bool body_obstacle() const noexcept override { return true; }
  void update_bounds(const UpdateContext& ctx, CellWindow& bounds) override;
  void update_costs(const UpdateContext& ctx, const CellWindow& window) override;

 private:
  struct Input {
    core::Grid<std::uint8_t> mask;
    core::Nanoseconds stamp{0};
    bool valid = false;
  };
  std::uint8_t mask_cost(std::uint8_t mask_value) const noexcept;
  void find_escape_area(int x, int y);

  std::uint8_t cost_;
  std::uint8_t escape_cost_;
  std::optional<core::GridGeometry> reference_;
  core::TripleBuffer<Input> input_;
  core::GridGeometry last_window_{};
  // Escape area: membership flags over the window and its bounding box (empty when none).
  std::vector<std::uint8_t> escape_;
  std::vector<int> queue_;
  CellWindow escape_box_{};
  int robot_x_ = -1;
  int robot_y_ = -1;
};

}  // namespace amr::costmap
