#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "amr/core/grid.hpp"
#include "amr/core/pose.hpp"
#include "amr/core/region.hpp"

namespace amr::sim {

/// The true state of one robot at one simulation step, as the metrics see it.
struct RobotSample {
  std::string id;
  core::Pose2 pose{};      ///< ground truth
  double speed_m_s = 0.0;  ///< signed body speed along its heading
  double radius_m = 0.3;
  std::optional<core::Pose2> estimate;  ///< AMCL's estimate, when it has one
  /// The true pose when `estimate` was taken, if not `pose` (an estimate that crossed a
  /// process boundary is older than the step; it is scored against where the robot was then).
  std::optional<core::Pose2> estimate_truth;
  bool plan_done = false;  ///< every plan step finished
  bool dwelling = false;   ///< executing a dwell step (not "waiting")
};

struct RobotMetrics {
  bool reached = false;
  double time_s = 0.0;  ///< sim time when the plan finished
  double path_length_m = 0.0;
  double prohibited_s = 0.0;
  double lane_violation_s = 0.0;
  double wait_s = 0.0;  ///< standing still (|v| < 0.05) with the plan unfinished
  double loc_rmse_m = 0.0;
  /// Smallest gap [m] between the robot's circle and an occupied world cell over the run
  /// (a field beyond DESIGN.md's list: amr tune ranks by it). Gaps of
  /// kClearanceHorizonM or more count as kClearanceHorizonM; 0 while touching.
  double min_clearance_m = 0.0;
};

/// The farthest [m] the clearance metric looks from a robot's circle.
inline constexpr double kClearanceHorizonM = 1.0;

struct RegionMetrics {
  int max_occupancy = 0;
  std::vector<std::string> entries;  ///< robots in the order they entered the polygon
};

struct Metrics {
  std::string scenario;
  bool completed = false;
  bool deadlock = false;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  int collisions = 0;
  double min_separation_m = 0.0;
  std::map<std::string, RobotMetrics> robots;
  std::map<std::string, RegionMetrics> regions;
};

/// Computes metrics.json exactly as DESIGN.md defines each field, step by step.
///
/// World cells are occupied at kLethalCost; prohibition-mask cells are prohibited at
/// kLethalCost; lane cells are any valid lane pixel. Collisions count contact *events*: a robot
/// touching the world, or two robots touching, counts once until they separate again.
class MetricsRecorder {
 public:
  struct Inputs {
    std::string scenario;
    const core::Grid<std::uint8_t>* world = nullptr;        ///< required
    const core::Grid<std::uint8_t>* prohibition = nullptr;  ///< optional
    const core::Grid<std::uint16_t>* lanes = nullptr;       ///< optional
    std::vector<core::Region> regions;
  };

  explicit MetricsRecorder(Inputs inputs);

  /// Records one step of `dt_s` ending at `sim_time_s`; samples in a fixed robot order.
  void record(double sim_time_s, double dt_s, const std::vector<RobotSample>& robots);
  /// Closes the run: `time_limit_hit` marks a deadlock when a plan is unfinished.
  Metrics finish(double wall_time_s, bool time_limit_hit);

  /// Contact between a disc and an occupied world cell.
  static bool touches_world(const core::Grid<std::uint8_t>& world, core::Vec2 centre,
                            double radius_m) noexcept;
  /// Gap [m] between the disc and the nearest occupied world cell (its square), at most
  /// `horizon_m`; 0 when they touch.
  static double world_gap_m(const core::Grid<std::uint8_t>& world, core::Vec2 centre,
                            double radius_m, double horizon_m) noexcept;

 private:
  Inputs in_;
  Metrics metrics_;
  std::map<std::string, core::Pose2> last_pose_;
  std::map<std::string, double> squared_error_sum_;
  std::map<std::string, std::uint64_t> estimate_count_;
  std::map<std::string, bool> touching_world_;
  std::map<std::string, bool> clearance_seen_;
  std::map<std::pair<std::string, std::string>, bool> touching_pair_;
  std::map<std::string, std::map<std::string, bool>> inside_region_;
  bool have_separation_ = false;
};

/// metrics.json text (DESIGN.md field names), pretty-printed.
std::string to_json(const Metrics& metrics);

}  // namespace amr::sim
