#pragma once

#include <array>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "amr/core/seqlock.hpp"
#include "amr/costmap/input_signal.hpp"
#include "amr/costmap/layer.hpp"
#include "amr/costmap/snapshot.hpp"

namespace amr::costmap {

struct CostmapOptions {
  /// Global: the map's geometry. Rolling: the window's size and resolution; its origin is the
  /// lattice anchor (normally the static map's origin) the window snaps to.
  core::GridGeometry geometry;
  bool rolling = false;
  std::string robot_id;  ///< this robot: the fleet layer never draws it
};

/// The master costmap: enabled layers, combined by maximum over the union of their changed
/// bounds, published as immutable snapshots (SnapshotBuffer). The maximum does not depend on
/// the order; the one order that matters (inflation grows the body obstacles) is kept by
/// updating every reads_body_obstacles() layer after all body_obstacle() layers.
///
/// When a heading_dependent() layer (the lane filter) is enabled, each snapshot also carries
/// the maximum of the other layers (heading_free_costs()): the master stays exactly the
/// paper's composition for the current yaw, and a local planner that scores the lane rule
/// along each trajectory's own direction reads the heading-free grid instead.
///
/// update() is the compose step (one thread). It is part of the real-time path: after warm-up
/// it allocates nothing and takes no lock, also while a rolling window moves (the layers
/// scroll their rings; a snapshot slot with an older origin is re-anchored with
/// core::Grid::set_origin and recomposed). Proven by test_costmap_no_alloc.
class LayeredCostmap {
 public:
  explicit LayeredCostmap(CostmapOptions options);
  LayeredCostmap(const LayeredCostmap&) = delete;
  LayeredCostmap& operator=(const LayeredCostmap&) = delete;

  /// Start-up: appends a layer (composition order = call order) and returns its handle.
  template <class L, class... Args>
  L& add_layer(Args&&... args) {
    auto layer = std::make_unique<L>(std::forward<Args>(args)...);
    L& handle = *layer;
    layer->resize(geometry_);
    layer->attach_signal(&signal_);
    owned_.push_back(std::move(layer));
    layers_.push_back(&handle);
    order_layers();
    return handle;
  }
  /// The layers in update order (as added, except that inflation follows its sources).
  std::span<Layer* const> layers() const noexcept { return layers_; }
  /// True when a heading_dependent() layer is enabled (snapshots carry a heading-free grid).
  bool has_heading_layer() const noexcept { return heading_layers_ > 0; }

  /// Input port (one writer thread): this robot's pose (drives the lane filter's yaw, the
  /// rolling window, the prohibition escape). A non-finite pose is rejected; the last good one
  /// stays in force.
  core::Status set_robot_pose(const core::Pose2& pose, double radius_m, core::Nanoseconds stamp);

  /// Compose step: takes new inputs, recomposes the changed window, publishes a snapshot.
  /// Returns true when a new snapshot was published. Real-time (see the class comment).
  bool update(core::Nanoseconds now);

  /// Compose thread: the next update() recomposes and republishes the whole window even when
  /// no layer changed (layers keep their own costs; used after a reset and by benchmarks).
  void invalidate_master() noexcept { force_full_ = true; }

  /// Readers (any thread): the newest complete snapshot.
  SnapshotHandle acquire() noexcept { return snapshots_.acquire(); }
  SnapshotBuffer& snapshots() noexcept { return snapshots_; }
  /// Bumped by every input port; the compose thread sleeps on it.
  InputSignal& signal() noexcept { return signal_; }
  /// Compose thread: the current window geometry.
  const core::GridGeometry& geometry() const noexcept { return geometry_; }
  const CostmapOptions& options() const noexcept { return options_; }
  /// Compose thread: the window recomposed by the last update() (empty when none).
  const CellWindow& last_window() const noexcept { return last_window_; }

 private:
  static constexpr std::uint64_t kHistory = 8;
  struct SelfPose {
    RobotPose pose;
    bool valid = false;
  };
  struct HistoryEntry {
    std::uint64_t version = 0;
    CellWindow window{};
  };
  void order_layers();
  bool follow_robot(const RobotPose& robot, std::array<CellWindow, 2>& exposed);
  CellWindow window_since(std::uint64_t version) const noexcept;
  void compose(CostmapSnapshot& out, const CellWindow& window) const noexcept;

  CostmapOptions options_;
  core::GridGeometry geometry_;
  long long lattice_x_ = 0;  ///< rolling: window origin in anchor-lattice cells
  long long lattice_y_ = 0;
  std::vector<std::unique_ptr<Layer>> owned_;
  std::vector<Layer*> layers_;
  std::size_t heading_layers_ = 0;
  core::SeqLock<SelfPose> robot_;
  InputSignal signal_;
  SnapshotBuffer snapshots_;
  std::array<HistoryEntry, kHistory> history_{};
  std::uint64_t version_ = 0;
  std::uint64_t geometry_epoch_version_ = 0;  ///< first version in the current geometry
  CellWindow last_window_{};
  core::Nanoseconds newest_input_{0};
  bool force_full_ = false;
};

}  // namespace amr::costmap
