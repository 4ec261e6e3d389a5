#include "amr/costmap/static_layer.hpp"

#include "amr/costmap/window_sampler.hpp"

namespace amr::costmap {

core::Status StaticLayer::set_map(core::Grid<std::uint8_t> costs, core::Nanoseconds stamp) {
  if (auto s = costs.geometry().validate(); !s) {
    return core::make_error(s.error().code, "static map: " + s.error().message);
  }
  if (costs.size() != costs.geometry().cell_count()) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            "static map: cell count does not match its geometry");
  }
  Input& slot = input_.back();
  slot.costs = std::move(costs);
  slot.stamp = stamp;
  slot.valid = true;
  input_.publish();
  notify();
  return {};
}

void StaticLayer::update_bounds(const UpdateContext& /*ctx*/, CellWindow& bounds) {
  if (input_.fetch()) {
    mark_dirty(CellWindow::full(grid_.width(), grid_.height()));
    note_input(input_.front().stamp);
  }
  report_dirty(bounds);
}

void StaticLayer::update_costs(const UpdateContext& ctx, const CellWindow& /*window*/) {
  const CellWindow d = take_dirty();
  if (d.empty()) {
    return;
  }
  const Input& in = input_.front();
  const std::uint8_t unknown = track_unknown_ ? core::kUnknownCost : core::kFreeCost;
  if (!in.valid) {
    grid_.fill(d, unknown);
    return;
  }
  const std::uint8_t* src = in.costs.data();
  WindowSampler(ctx.window, in.costs.geometry())
      .fill_runs(
          grid_, d,
          [&](std::uint8_t* dst, std::size_t i, int n) {
            for (int k = 0; k < n; ++k) {
              const std::uint8_t c = src[i + static_cast<std::size_t>(k)];
              dst[k] = c == core::kUnknownCost ? unknown : c;
            }
          },
          [&](std::uint8_t* dst, int n) { std::fill(dst, dst + n, unknown); });
}

}  // namespace amr::costmap
