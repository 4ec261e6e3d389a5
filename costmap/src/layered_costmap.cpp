#include "amr/costmap/layered_costmap.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace amr::costmap {

LayeredCostmap::LayeredCostmap(CostmapOptions options)
    : options_(std::move(options)), geometry_(options_.geometry) {
  snapshots_.reset(geometry_);
}

void LayeredCostmap::order_layers() {
  // Start-up only. Stable: layers keep their listed order, except that a layer reading the
  // body obstacles moves behind the last body_obstacle() layer.
  std::vector<Layer*> sources;
  std::vector<Layer*> readers;
  std::vector<Layer*> ordered;
  std::size_t last_source = 0;
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    if (layers_[i]->body_obstacle()) {
      last_source = i + 1;
    }
  }
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    Layer* l = layers_[i];
    if (l->reads_body_obstacles() && i < last_source) {
      readers.push_back(l);
      continue;
    }
    ordered.push_back(l);
    if (i + 1 == last_source) {
      ordered.insert(ordered.end(), readers.begin(), readers.end());
      readers.clear();
    }
  }
  ordered.insert(ordered.end(), readers.begin(), readers.end());
  layers_ = std::move(ordered);
  const std::size_t heading = static_cast<std::size_t>(std::count_if(
      layers_.begin(), layers_.end(), [](const Layer* l) { return l->heading_dependent(); }));
  if ((heading > 0) != (heading_layers_ > 0)) {
    snapshots_.reset(geometry_, heading > 0);
  }
  heading_layers_ = heading;
}

core::Status LayeredCostmap::set_robot_pose(const core::Pose2& pose, double radius_m,
                                            core::Nanoseconds stamp) {
  if (auto s = check_pose(pose, "robot pose"); !s) {
    return s;
  }
  SelfPose p;
  p.pose.id = RobotId::from(options_.robot_id);
  p.pose.pose = pose;
  p.pose.radius_m = radius_m;
  p.pose.stamp = stamp;
  p.valid = true;
  robot_.write(p);
  signal_.notify();
  return {};
}

bool LayeredCostmap::follow_robot(const RobotPose& robot, std::array<CellWindow, 2>& exposed) {
  const double res = options_.geometry.resolution_m;
  const core::Vec2 local =
      core::inverse_transform_point(options_.geometry.origin, robot.pose.position());
  const long long gx = static_cast<long long>(std::floor(local.x / res)) - geometry_.width / 2;
  const long long gy = static_cast<long long>(std::floor(local.y / res)) - geometry_.height / 2;
  if (gx == lattice_x_ && gy == lattice_y_) {
    return false;
  }
  const long long dx = gx - lattice_x_;
  const long long dy = gy - lattice_y_;
  lattice_x_ = gx;
  lattice_y_ = gy;
  geometry_.origin =
      core::compose(options_.geometry.origin,
                    core::Pose2{static_cast<double>(gx) * res, static_cast<double>(gy) * res, 0.0});
  const int w = geometry_.width;
  const int h = geometry_.height;
  exposed = {};
  if (std::llabs(dx) >= w || std::llabs(dy) >= h) {
    exposed[0] = CellWindow::full(w, h);
    return true;
  }
  const int sx = static_cast<int>(dx);
  const int sy = static_cast<int>(dy);
  exposed[0] = sx > 0 ? CellWindow{w - sx, 0, w, h} : CellWindow{0, 0, -sx, h};
  exposed[1] = sy > 0 ? CellWindow{0, h - sy, w, h} : CellWindow{0, 0, w, -sy};
  for (Layer* layer : layers_) {
    layer->scroll(sx, sy);
  }
  return true;
}

CellWindow LayeredCostmap::window_since(std::uint64_t version) const noexcept {
  const CellWindow all = CellWindow::full(geometry_.width, geometry_.height);
  if (version == 0 || version < geometry_epoch_version_ || version_ - version >= kHistory) {
    return all;
  }
  CellWindow w{};
  for (std::uint64_t v = version + 1; v <= version_; ++v) {
    const HistoryEntry& e = history_[v % kHistory];
    if (e.version != v) {
      return all;
    }
    w = w.united(e.window);
  }
  return w;
}

void LayeredCostmap::compose(CostmapSnapshot& out, const CellWindow& window) const noexcept {
  const CellWindow w = window.clipped(geometry_.width, geometry_.height);
  if (w.empty()) {
    return;
  }
  const bool split = heading_layers_ > 0;
  // Without a heading-dependent layer the master is built in place; with one, the other
  // layers go into the heading-free grid first and the master is that plus the lane rule.
  std::uint8_t* base = split ? out.heading_free_.data() : out.costs_.data();
  std::uint8_t* master = out.costs_.data();
  const auto stride = static_cast<std::size_t>(geometry_.width);
  const auto n_row = static_cast<std::size_t>(w.x1 - w.x0);
  const auto max_into = [](std::uint8_t* row, const Layer& layer, const CellWindow& r) {
    layer.costs().for_each_run(r, [row](int, int x, const std::uint8_t* p, int n) {
      std::uint8_t* d = row + x;
      for (int i = 0; i < n; ++i) {
        d[i] = std::max(d[i], p[i]);
      }
    });
  };
  // Row by row, every layer in turn: the row stays in L1, so memory traffic is one read per
  // layer cell and one write per master cell.
  for (int y = w.y0; y < w.y1; ++y) {
    const CellWindow row{w.x0, y, w.x1, y + 1};
    const std::size_t offset = static_cast<std::size_t>(y) * stride;
    std::uint8_t* base_row = base + offset;
    bool first = true;
    for (const Layer* layer : layers_) {
      if (layer->heading_dependent()) {
        continue;
      }
      if (first) {
        first = false;
        layer->costs().for_each_run(row, [base_row](int, int x, const std::uint8_t* p, int n) {
          std::memcpy(base_row + x, p, static_cast<std::size_t>(n));
        });
      } else {
        max_into(base_row, *layer, row);
      }
    }
    if (first) {
      std::memset(base_row + w.x0, 0, n_row);
    }
    if (!split) {
      continue;
    }
    std::uint8_t* master_row = master + offset;
    std::memcpy(master_row + w.x0, base_row + w.x0, n_row);
    for (const Layer* layer : layers_) {
      if (layer->heading_dependent()) {
        max_into(master_row, *layer, row);
      }
    }
  }
}

bool LayeredCostmap::update(core::Nanoseconds now) {
  const SelfPose self = robot_.read();
  UpdateContext ctx;
  ctx.now = now;
  ctx.has_robot = self.valid;
  ctx.robot = self.pose;
  ctx.robot.id = RobotId::from(options_.robot_id);
  std::array<CellWindow, 2> exposed{};
  bool moved = false;
  if (options_.rolling && self.valid) {
    moved = follow_robot(self.pose, exposed);
    if (moved) {
      for (Layer* layer : layers_) {
        layer->on_scrolled(exposed);
      }
    }
  }
  ctx.window = geometry_;
  CellWindow bounds{};
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    ctx.below = std::span<Layer* const>(layers_.data(), i);
    layers_[i]->update_bounds(ctx, bounds);
  }
  if (force_full_) {
    bounds = CellWindow::full(geometry_.width, geometry_.height);
    force_full_ = false;
  }
  const CellWindow window = bounds.clipped(geometry_.width, geometry_.height);
  const bool pending = snapshots_.latest_for_writer().version() < version_;
  if (window.empty() && !moved && !pending && version_ > 0) {
    last_window_ = {};
    return false;
  }
  for (std::size_t i = 0; i < layers_.size(); ++i) {
    ctx.below = std::span<Layer* const>(layers_.data(), i);
    layers_[i]->update_costs(ctx, window);
  }
  if (self.valid) {
    newest_input_ = std::max(newest_input_, self.pose.stamp);
  }
  for (const Layer* layer : layers_) {
    newest_input_ = std::max(newest_input_, layer->newest_input());
  }
  if (!window.empty() || moved || version_ == 0) {
    ++version_;
    if (moved) {
      geometry_epoch_version_ = version_;
    }
    history_[version_ % kHistory] = {
        version_, moved ? CellWindow::full(geometry_.width, geometry_.height) : window};
  }
  last_window_ = window;
  CostmapSnapshot* slot = snapshots_.begin_write();
  if (slot == nullptr) {
    return false;  // every other slot is pinned by readers: publish on the next update
  }
  CellWindow region = window_since(slot->version_);
  if (!slot->costs_.geometry().same_as(geometry_)) {
    // The rolling window moved since this slot was filled: same size, new origin. Its cells
    // are recomposed whole (region and lane layers redraw the whole window on a move anyway,
    // and composition reads each layer cell once).
    slot->costs_.set_origin(geometry_.origin);
    if (slot->has_heading_free_) {
      slot->heading_free_.set_origin(geometry_.origin);
    }
    region = CellWindow::full(geometry_.width, geometry_.height);
  }
  compose(*slot, region);
  slot->version_ = version_;
  slot->newest_input_ = newest_input_;
  snapshots_.publish();
  return true;
}

}  // namespace amr::costmap
