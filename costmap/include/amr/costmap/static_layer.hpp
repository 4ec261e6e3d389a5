#pragma once

#include <cstdint>

#include "amr/core/seqlock.hpp"
#include "amr/costmap/layer.hpp"

namespace amr::costmap {

/// The static map (map_server costs: 0 free, 254 occupied, 255 unknown, graded in between),
/// sampled into the window. Cells outside the map and unknown cells cost 255 when
/// `track_unknown`, else 0 (costmap_2d `track_unknown_space`).
class StaticLayer final : public Layer {
 public:
  explicit StaticLayer(bool track_unknown) : Layer("static"), track_unknown_(track_unknown) {}

  /// Input port (one writer thread): a new map. Fails for an invalid geometry or a cell count
  /// that does not match it; the previous map stays in force.
  core::Status set_map(core::Grid<std::uint8_t> costs, core::Nanoseconds stamp);

  bool body_obstacle() const noexcept override { return true; }
  void update_bounds(const UpdateContext& ctx, CellWindow& bounds) override;
  void update_costs(const UpdateContext& ctx, const CellWindow& window) override;

 private:
  struct Input {
    core::Grid<std::uint8_t> costs;
    core::Nanoseconds stamp{0};
    bool valid = false;
  };
  bool track_unknown_;
  core::TripleBuffer<Input> input_;
};

}  // namespace amr::costmap
