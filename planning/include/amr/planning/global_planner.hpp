#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "amr/config/planner_config.hpp"
#include "amr/core/lane_rule.hpp"
#include "amr/planning/global_plan.hpp"

namespace amr::planning {

/// Cost model of the global planner (ROS global_planner / NavFn names).
///
/// An edge from cell a to its 8-neighbour b of length `len` (1 or sqrt 2 cells) costs
///   len * (neutral_cost + cost_factor * max(cell_cost(b), lane_cost(a, b)))
/// where cell_cost is the master cost (unknown -> unknown_cost when allowed) and lane_cost is
/// the larger of core::lane_pixel_cost(edge direction, lane[a]) and (..., lane[b]): the
/// paper's Algorithm 1 evaluated for the direction of travel along the edge, not the robot's
/// yaw. The edge is blocked when b's cost or the lane cost reaches lethal_cost, and a diagonal
/// edge also when either cell it squeezes past is blocked.
struct GlobalPlannerParams {
  double neutral_cost = 50.0;
  double cost_factor = 3.0;
  int lethal_cost = 253;
  bool allow_unknown = true;
  int unknown_cost = 128;
  bool lane_aware = true;
  bool smooth_path = true;
  RegionPolicy region_policy = RegionPolicy::stop;
  double region_stop_distance_m = 0.3;  ///< [m] stop point clearance from the inflation region
  /// [m] a blocked goal is replaced by the nearest traversable cell this close (0: no).
  double goal_tolerance_m = 0.0;
  int max_shortcut_cells = 200;  ///< longest straight segment the smoother tries
  /// [m] A region without usable wait points: the stop target moves at least this far off the
  /// path's axis (one body width), to a traversable spot beside it, so a waiting robot leaves
  /// the region's mouth free for the robot coming out. 0: stop on the axis.
  double wait_offset_m = 0.0;
  core::LaneRule lane_rule{};

  /// The lane rule is the lane filter's (costmap.lane), so both evaluate the same Algorithm 1.
  static GlobalPlannerParams from_config(const config::PlannerConfig& config,
                                         const core::LaneRule& lane_rule);
};

/// A* on the global master costmap: 8-connected, octile heuristic (admissible: neutral_cost
/// times the octile distance), ties broken towards the goal.
///
/// The costs handed in must not already contain the yaw-dependent lane filter layer: the
/// planner evaluates the lane rule itself, per edge direction, from the lane mask.
///
/// No allocation per query once reserve() (or a first query) has sized the work arrays for
/// the grid and the output plan has grown to the path length; the work arrays are stamped
/// per query so nothing is cleared cell by cell. Not thread-safe: one planner per thread.
class GlobalPlanner {
 public:
  /// Internal cost of a cell that cannot be entered (lethal, unknown when not allowed, avoided).
  static constexpr int kBlockedCost = std::numeric_limits<int>::max();

  explicit GlobalPlanner(GlobalPlannerParams params = {});

  const GlobalPlannerParams& params() const noexcept { return params_; }
  void set_params(const GlobalPlannerParams& params);

  /// Sizes the work arrays for grids of this many cells (warm-up, allocates).
  void reserve(std::size_t cell_count);

  /// Plans from request.start to request.goal into `out` (cleared first; its capacity is
  /// reused). On failure `out` is empty and the status says why.
  PlanStatus plan(const PlanRequest& request, GlobalPlan& out);

 private:
  /// An open-set entry: f in the high word, the cell in the low word (heap_key), so an
  /// order test is one integer compare and an entry is 8 bytes.
  using HeapEntry = std::uint64_t;
  static std::uint32_t cell_of(HeapEntry e) noexcept { return static_cast<std::uint32_t>(e); }

  void rebuild_lane_table(double origin_yaw_rad);
  /// The traversable cell within goal_tolerance_m of `goal` nearest to it, favouring the side
  /// of `start`; none when every such cell is blocked.
  std::optional<std::uint32_t> stand_in_goal(const core::Grid<std::uint8_t>& costs, core::Cell goal,
                                             core::Vec2 start) const;
  void mark_avoided_regions(const PlanRequest& request);
  bool search(const PlanRequest& request, std::uint32_t start, std::uint32_t goal, GlobalPlan& out);
  void smooth_and_emit(const PlanRequest& request, GlobalPlan& out);
  void emit_grid_path(const PlanRequest& request, GlobalPlan& out);
  void side_wait_spot(const PlanRequest& request, const core::Region& region,
                      const GlobalPlan& plan, RegionStop& stop) const;
  void find_region_stops(const PlanRequest& request, GlobalPlan& out) const;
  /// `spot` is reached from the path at or before the stop by a straight traversable line
  /// that stays out of `region`'s inflation region.
  static bool taken(const PlanRequest& request, core::Vec2 spot);
  bool reachable_beside(const PlanRequest& request, const core::Region& region,
                        const GlobalPlan& plan, const RegionStop& stop, core::Vec2 spot) const;

  // Cost helpers (see GlobalPlannerParams). kBlocked marks a cell that cannot be entered.
  // Inline with a per-parameter-set table: the search asks up to three times per neighbour.
  int cell_cost(const core::Grid<std::uint8_t>& costs, std::uint32_t cell) const noexcept {
    if (any_avoided_ && avoided_[cell] != 0) {
      return kBlockedCost;
    }
    return raw_cost_table_[costs[cell]];
  }
  void rebuild_raw_cost_table() noexcept;
  int lane_cost(const PlanRequest& request, int direction, std::uint32_t from,
                std::uint32_t to) const noexcept;
  bool line_ok(const PlanRequest& request, std::uint32_t from_cell, std::uint32_t to_cell,
               int max_cost) const noexcept;

  // Indexed binary heap over heap_ with positions in pos_ (decrease-key: the open set stays
  // small, under 10 000 entries on 2000 x 2000, where lazy re-pushing grew it to 100 000).
  static std::uint64_t heap_key(float f, std::uint32_t cell) noexcept;
  void heap_push_or_decrease(std::uint32_t cell, float f);
  std::uint32_t heap_pop();

  /// Per-cell search state in one record, so relaxing a neighbour touches one cache line.
  struct Node {
    float g = 0.0F;            ///< cost from the start
    std::uint32_t stamp = 0;   ///< 2*generation: seen this query; +1: closed
    std::uint32_t parent = 0;  ///< cell index
  };

  GlobalPlannerParams params_;
  /// Raw master cost (0..255) -> the cost an edge into it pays, or kBlockedCost.
  std::array<int, 256> raw_cost_table_{};
  std::vector<Node> nodes_;
  std::vector<HeapEntry> heap_;
  /// Heap position per cell while open: apart from nodes_ so that the sifts' position updates
  /// land in a 4-byte-per-cell array (4x denser in cache than the node records).
  std::vector<std::uint32_t> pos_;
  std::vector<std::uint8_t> avoided_;  ///< 1 inside an avoided region's inflation region
  bool any_avoided_ = false;
  std::vector<std::uint8_t> effective_;  ///< per grid_path cell: the cost it was entered with
  std::vector<std::size_t> waypoints_;   ///< grid_path indices kept by the smoother
  std::uint32_t generation_ = 0;
  /// lane_table_[d][pixel]: core::lane_pixel_cost for direction d; index 36000 = no lane.
  std::array<std::vector<std::uint8_t>, 8> lane_table_;
  double lane_table_yaw_ = 0.0;
  bool lane_table_valid_ = false;
};

}  // namespace amr::planning
