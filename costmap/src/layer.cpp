#include "amr/costmap/layer.hpp"

#include <cmath>

namespace amr::costmap {

void Layer::resize(const core::GridGeometry& window) {
  grid_.reset(window.width, window.height, 0);
  dirty_ = CellWindow::full(window.width, window.height);
}

void Layer::on_scrolled(std::span<const CellWindow> exposed) {
  for (const CellWindow& w : exposed) {
    grid_.fill(w, 0);
    mark_dirty(w);
  }
}

core::Status check_pose(const core::Pose2& pose, const char* port) {
  if (!core::is_finite(pose)) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            std::string(port) + ": pose must be finite (x, y, yaw), got (" +
                                std::to_string(pose.x) + ", " + std::to_string(pose.y) + ", " +
                                std::to_string(pose.yaw) + ")");
  }
  return {};
}

std::string describe_geometry(const core::GridGeometry& g) {
  return std::to_string(g.width) + " x " + std::to_string(g.height) + " cells at " +
         std::to_string(g.resolution_m) + " m, origin (" + std::to_string(g.origin.x) + ", " +
         std::to_string(g.origin.y) + ", " + std::to_string(g.origin.yaw) + ")";
}

}  // namespace amr::costmap
