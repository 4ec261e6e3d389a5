#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>

#include "amr/core/lane_rule.hpp"
#include "amr/core/seqlock.hpp"
#include "amr/costmap/layer.hpp"

namespace amr::costmap {

/// The paper's lane filter (Algorithm 1): each lane cell costs core::lane_pixel_cost(robot
/// yaw, pixel, rule); cells without a lane (65535) cost 0. Recomputed over the whole window
/// when the robot's yaw moved more than `yaw_step_rad` from the yaw of the last computation.
/// A 65536-entry table built from core::lane_pixel_cost for the current yaw makes the per-cell
/// work one lookup (the values are exactly Algorithm 1's, pixel by pixel).
class LaneLayer final : public Layer {
 public:
  LaneLayer(const core::LaneRule& rule, double yaw_step_rad)
      : Layer("lane"), rule_(rule), yaw_step_rad_(yaw_step_rad) {}

  void set_reference_geometry(const core::GridGeometry& map) { reference_ = map; }

  /// Input port (one writer thread): directions in 0.01 deg (0..35999) or 65535. Fails for a
  /// geometry not matching the reference map or a pixel out of range; the previous mask stays.
  core::Status set_lanes(core::Grid<std::uint16_t> lanes, core::Nanoseconds stamp);

  /// The yaw [rad] the current costs were computed for (NaN before the first computation).
  double computed_yaw() const noexcept { return computed_yaw_; }

  bool heading_dependent() const noexcept override { return true; }
  void update_bounds(const UpdateContext& ctx, CellWindow& bounds) override;
  void update_costs(const UpdateContext& ctx, const CellWindow& window) override;

 private:
  struct Input {
    core::Grid<std::uint16_t> lanes;
    core::Nanoseconds stamp{0};
    bool valid = false;
  };
  void build_table(double yaw_rad) noexcept;

  core::LaneRule rule_;
  double yaw_step_rad_;
  std::optional<core::GridGeometry> reference_;
  core::TripleBuffer<Input> input_;
  double computed_yaw_ = std::numeric_limits<double>::quiet_NaN();
  std::array<std::uint8_t, 65536> table_{};  ///< cost per 16-bit pixel value
};

}  // namespace amr::costmap
