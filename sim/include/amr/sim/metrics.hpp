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
  /// Every step was executed, some possibly abandoned: the robot has nothing left to do, so it
  /// is neither waiting nor stuck.
  bool mission_over = false;
  /// Goals the robot gave up on so far (RobotNode's failed mission steps).
  std::size_t abandoned = 0;
  std::string waiting_for_region;  ///< region id while it waits for that region's ticket
  /// What the robot says it is doing ("waiting_for_region narrow", "recovering", ...): names
  /// where a robot waited or got stuck in the report. Empty when unknown.
  std::string activity;
};

/// A stretch in which a robot with its plan unfinished, not dwelling, stayed within
/// kStuckRadiusM of where the stretch began for at least kStuckWindowS of sim time (Nav2's
/// progress checker: the anchor moves on once the robot leaves the radius).
struct StuckEpisode {
  std::string robot;
  double start_s = 0.0;     ///< [s] sim time the robot stopped making progress
  double duration_s = 0.0;  ///< [s] until it moved on, finished, dwelled or the run ended
  core::Vec2 where{};       ///< [m] true position at the start of the stretch
  std::string activity;     ///< what the robot said it was doing when the episode began
  bool recovered = false;   ///< false: still stuck when the run ended
};

/// Required movement of the stuck-episode rule: kStuckRadiusM in kStuckWindowS.
inline constexpr double kStuckRadiusM = 0.5;
inline constexpr double kStuckWindowS = 10.0;

/// Time spent waiting at one place: a region a robot waited for, or else the 1 m cell it
/// stood still in (named "x,y" by its centre).
struct WaitPlace {
  std::string place;
  double wait_s = 0.0;              ///< [s] summed over robots
  std::vector<std::string> robots;  ///< who waited there, in order of first wait
};

struct RobotMetrics {
  bool reached = false;
  double time_s = 0.0;  ///< sim time when the plan finished
  double path_length_m = 0.0;
  double prohibited_s = 0.0;
  double lane_violation_s = 0.0;
  double wait_s = 0.0;        ///< standing still (|v| < 0.05) with the plan unfinished
  std::size_t abandoned = 0;  ///< goals given up on (RobotNode's failed steps)
  int stuck_episodes = 0;     ///< see StuckEpisode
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
  /// Samples (true poses, every record()) in which two or more robot centres lay inside one
  /// region polygon; one count per region and sample.
  int region_violations = 0;
  std::map<std::string, RobotMetrics> robots;
  std::map<std::string, RegionMetrics> regions;
  std::vector<StuckEpisode> stuck;  ///< in order of their start
  std::vector<WaitPlace> waits;     ///< longest first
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

  /// Progress anchor of one robot (see StuckEpisode).
  struct Progress {
    bool active = false;  ///< plan unfinished and not dwelling at the last sample
    core::Vec2 anchor{};
    double anchor_s = 0.0;
    std::string anchor_activity;
    int episode = -1;  ///< index into metrics_.stuck while stuck
  };
  void track_progress(const RobotSample& r, double sim_time_s);
  void track_wait(const RobotSample& r, bool waiting, double dt_s);
  std::map<std::string, Progress> progress_;
  std::map<std::string, WaitPlace> wait_places_;
};

/// metrics.json text (DESIGN.md field names), pretty-printed.
std::string to_json(const Metrics& metrics);

}  // namespace amr::sim
