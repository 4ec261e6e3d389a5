#pragma once

#include <span>
#include <string>

#include "amr/core/clock.hpp"
#include "amr/core/cost_values.hpp"
#include "amr/core/grid.hpp"
#include "amr/costmap/input_signal.hpp"
#include "amr/costmap/inputs.hpp"
#include "amr/costmap/layer_grid.hpp"

namespace amr::costmap {

class Layer;

/// What a layer sees during one composition (compose thread only).
struct UpdateContext {
  core::GridGeometry window;      ///< the master's geometry now (rolling: moves with the robot)
  core::Nanoseconds now{0};       ///< costmap clock
  bool has_robot = false;         ///< false until this robot's first pose arrived
  RobotPose robot;                ///< this robot's newest pose
  std::span<Layer* const> below;  ///< enabled layers composed before this one, in order
};

/// A costmap layer after Nav2's: first update_bounds() (take new inputs, say which cells
/// change), then update_costs() over the window (the union of every layer's bounds). Each layer
/// keeps its costs in its own LayerGrid in the master's geometry; LayeredCostmap combines
/// them by maximum. Layers are held by handle (a typed pointer), never looked up by name.
///
/// Input ports (set_...) are called from other threads; each port has one writer thread and
/// publishes through a SeqLock / TripleBuffer, then notifies the compose thread. update_bounds()
/// and update_costs() are part of the real-time composition: no allocation, no lock.
class Layer {
 public:
  explicit Layer(std::string name) : name_(std::move(name)) {}
  virtual ~Layer() = default;
  Layer(const Layer&) = delete;
  Layer& operator=(const Layer&) = delete;

  const std::string& name() const noexcept { return name_; }
  /// True for a layer whose costs depend on this robot's heading (the lane filter): it is in
  /// the master, but not in the snapshot's heading-free grid, because a local planner scores
  /// it along each trajectory's own direction of travel instead of the current yaw.
  virtual bool heading_dependent() const noexcept { return false; }
  /// True for a layer whose lethal cells are obstacles to the robot's body (static map,
  /// sensed obstacles, keep-out): the inflation layer grows exactly these, wherever they are
  /// listed. Lanes (direction rules for the centre), the fleet layer (inflates its own
  /// discs) and regions (already grown by their margin) are not inflated.
  virtual bool body_obstacle() const noexcept { return false; }
  /// True for a layer that derives its costs from the body obstacles (inflation):
  /// LayeredCostmap updates it after every body_obstacle() layer, whatever the listed order,
  /// so a keep-out listed after `inflation` is inflated all the same.
  virtual bool reads_body_obstacles() const noexcept { return false; }
  const LayerGrid& costs() const noexcept { return grid_; }
  /// Stamp of the newest input the layer's costs contain (0 before any input).
  core::Nanoseconds newest_input() const noexcept { return newest_input_; }

  /// Start-up: size the layer to the master window (allocates). Everything becomes dirty.
  virtual void resize(const core::GridGeometry& window);
  /// The rolling window moved by (dx, dy) cells (already scrolled); `exposed` are the cells
  /// that came in. Default: reset them to 0 and mark them dirty. Real-time.
  virtual void on_scrolled(std::span<const CellWindow> exposed);
  /// Real-time: pick up new inputs and grow `bounds` (window cells) by every cell whose cost
  /// will change. `bounds` arrives holding the union of the layers below.
  virtual void update_bounds(const UpdateContext& ctx, CellWindow& bounds) = 0;
  /// Real-time: make costs() correct over `window`. Cells outside keep their value.
  virtual void update_costs(const UpdateContext& ctx, const CellWindow& window) = 0;

  /// LayeredCostmap: the rolling window moved by (dx, dy) cells (ring offset only, no copy).
  void scroll(int dx, int dy) noexcept { grid_.scroll(dx, dy); }
  /// Set by LayeredCostmap: the ports notify it after publishing an input.
  void attach_signal(InputSignal* signal) noexcept { signal_ = signal; }

 protected:
  void notify() const noexcept {
    if (signal_ != nullptr) {
      signal_->notify();
    }
  }
  void mark_dirty(const CellWindow& w) noexcept {
    dirty_ = dirty_.united(w.clipped(grid_.width(), grid_.height()));
  }
  /// Moves the layer's own dirty cells into `bounds`.
  void report_dirty(CellWindow& bounds) const noexcept { bounds = bounds.united(dirty_); }
  /// Takes the dirty window for recomputation and clears it.
  CellWindow take_dirty() noexcept {
    const CellWindow d = dirty_;
    dirty_ = {};
    return d;
  }
  void note_input(core::Nanoseconds stamp) noexcept {
    newest_input_ = std::max(newest_input_, stamp);
  }

  LayerGrid grid_;
  CellWindow dirty_{};

 private:
  std::string name_;
  core::Nanoseconds newest_input_{0};
  InputSignal* signal_ = nullptr;
};

/// Validates a pose for an input port: finite x, y, yaw.
core::Status check_pose(const core::Pose2& pose, const char* port);
/// "W x H cells at R m, origin (x, y, yaw)" for messages.
std::string describe_geometry(const core::GridGeometry& g);

}  // namespace amr::costmap
