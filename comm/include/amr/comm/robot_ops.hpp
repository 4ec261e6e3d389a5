#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "amr/comm/ports.hpp"
#include "amr/config/comm_config.hpp"
#include "amr/core/grid.hpp"
#include "amr/core/pose.hpp"
#include "amr/core/result.hpp"

namespace amr::comm {

/// A navigation goal for one robot (`/<robot>/goal`); it replaces the robot's mission.
struct GoalSample {
  std::string robot_id;
  std::uint64_t seq = 0;      ///< the sender's id of this goal, > 0; echoed in the status
  std::int64_t stamp_ns = 0;  ///< [ns] source time, CLOCK_REALTIME
  core::Pose2 goal{};         ///< [m, m, rad] map frame
};

/// What a robot says about itself (`/<robot>/status`), see RobotStatus in amr_msgs.idl.
struct RobotStatusSample {
  std::string robot_id;
  std::int64_t stamp_ns = 0;  ///< [ns] CLOCK_REALTIME
  std::string state;          ///< robot::NodeState name
  core::Pose2 pose{};         ///< [m, m, rad] localized, map frame
  core::Twist2 velocity{};    ///< [m/s, rad/s]
  bool localized = false;
  std::uint32_t step = 0;  ///< index of the mission step being executed
  std::uint32_t steps = 0;
  bool mission_done = false;
  std::uint32_t failed_steps = 0;
  std::string waiting_for;  ///< region id while waiting_for_region
  std::string safety;       ///< control::SafetyState name
  std::string stop_reason;  ///< control::StopReason name
  std::string faults;       ///< wheel-module faults, "" when none
  std::string last_problem;
  std::uint64_t goal_seq = 0;    ///< the last goal received, 0 = none
  std::string goal_result;       ///< "accepted" | "rejected" | ""
  std::string goal_reason;       ///< why rejected
  bool loc_uncertain = true;     ///< localization health: "uncertain"
  double loc_std_xy_m = 0.0;     ///< [m]
  double loc_std_yaw_rad = 0.0;  ///< [rad]
  double loc_explained = 0.0;    ///< [0..1]
  std::uint32_t loc_beams_excluded_fleet = 0;
  /// Samples this robot's readers could not decode, per topic ("rt/ticket_reply 3, ..."),
  /// "" when none (comm::wire_health()).
  std::string malformed;
};

/// A robot's global plan (`/<robot>/plan`, nav_msgs/Path on the wire, as rviz2 shows it).
struct PlanSample {
  std::string robot_id;
  std::int64_t stamp_ns = 0;       ///< [ns] CLOCK_REALTIME when the plan was made
  std::string frame_id = "map";    ///< the poses' frame
  std::vector<core::Pose2> poses;  ///< [m, m, rad] start ... goal; empty: no plan
};

/// [poses] the most a plan may have on the wire (a 500 m route at 5 cm); more is rejected.
inline constexpr std::size_t kMaxPlanPoses = 10'000;

/// One lidar sweep (`/<robot>/scan`), sensor_msgs/LaserScan layout.
struct ScanSample {
  std::int64_t stamp_ns = 0;  ///< [ns] when the sweep was taken
  float angle_min_rad = 0.0F;
  float angle_increment_rad = 0.0F;
  float range_min_m = 0.0F;
  float range_max_m = 0.0F;     ///< > range_min_m
  core::Pose2 sensor_pose{};    ///< [m, m, rad] mounting pose on the robot base
  std::vector<float> ranges_m;  ///< NaN = no measurement, +inf = no return
};

/// [beams] the most a scan may have on the wire; more is rejected as oversized.
inline constexpr std::size_t kMaxScanBeams = 100'000;

/// [seq] Goals from the ROS 2 face's `<ns>/goal_pose` (rviz2's "2D Goal Pose") get seqs
/// kRosGoalSeqBase + 1, + 2, ... from the port (per port, from its start), in [2^52, 2^53).
/// Operators' seqs (`amr ctl goto`, the dashboard) are wall-clock microseconds, about 1.8e15
/// in 2026, and reach 2^52 (4.5e15) only in 2112, so the two never meet; below 2^53 a seq is
/// still exact as a JSON / JavaScript number (the dashboard's goal_seq).
inline constexpr std::uint64_t kRosGoalSeqBase = std::uint64_t{1} << 52;

/// A covariance of (x [m], y [m], yaw [rad]) as a 3x3 row-major matrix: xx at 0, xy at 1,
/// x-yaw at 2, yy at 4, y-yaw at 5, yaw-yaw at 8.
using PlanarCovariance = std::array<double, 9>;

/// AMCL's estimate for `<ns>/amcl_pose` (ROS 2 face, map frame).
struct AmclPoseSample {
  std::int64_t stamp_ns = 0;  ///< [ns] CLOCK_REALTIME of the filter update
  core::Pose2 pose{};         ///< [m, m, rad] robot base in the map frame
  PlanarCovariance covariance{};
};

/// Odometry and the frames of `/tf` (ROS 2 face): map -> odom -> base.
struct OdometryTfSample {
  std::int64_t stamp_ns = 0;    ///< [ns] CLOCK_REALTIME
  core::Pose2 odom_pose{};      ///< [m, m, rad] the base in the odom frame (wheel odometry)
  core::Twist2 twist{};         ///< [m/s, rad/s] in the base frame
  core::Pose2 map_from_odom{};  ///< [m, m, rad] the odom frame in the map frame (AMCL)
};

/// Which of a robot's costmaps (`<ns>/local_costmap/costmap`, `<ns>/global_costmap/costmap`).
enum class RosCostmap { local, global };

struct DaemonHandlers {
  std::function<void(const GoalSample&)> on_goal;
  /// A goal that failed validation on arrival (NaN, wrong robot, seq 0): `seq` as received.
  std::function<void(std::uint64_t seq, const std::string& reason)> on_bad_goal;
  std::function<void(const ScanSample&)> on_scan;
  std::function<void(const Rejection&)> on_rejected;  ///< any other dropped message (scans)
  /// ROS 2 face: `<ns>/initialpose` (rviz2's "2D Pose Estimate") in the map frame, with a
  /// finite pose and positive variances; the robot re-initialises AMCL around it. Refused
  /// ones (another frame, NaN, a variance <= 0) go to on_rejected with the reason.
  std::function<void(const core::Pose2& pose, const PlanarCovariance& covariance)> on_initial_pose;
};

/// The robot daemon's operator side: goals and scans in, status out. Handlers run on Fast DDS
/// listener threads and must not block.
///
/// With `comm.ros2.enabled` (the ROS 2 face, docs/amrd.md) the same participant also reads
/// `<ns>/goal_pose` (into on_goal), `<ns>/initialpose` (on_initial_pose) and, with scans,
/// `<ns>/scan` (sensor_msgs/LaserScan into on_scan, mounted by `/tf_static` or
/// comm.ros2.scan_mount), and writes what the publish_ros_* calls hand it. With the face off
/// none of those readers or writers exists and the publish_ros_* calls do nothing.
class DaemonPort {
 public:
  virtual ~DaemonPort() = default;
  /// `with_scans`: also subscribe to `/<robot>/scan` (and, face on, the ROS 2 `<ns>/scan`).
  virtual core::Status start(DaemonHandlers handlers, bool with_scans) = 0;
  virtual core::Status publish_status(const RobotStatusSample& status) = 0;
  /// `/<robot>/plan`: the robot's newest global plan (on change; transient local).
  virtual core::Status publish_plan(const PlanSample& plan) = 0;

  /// True when the ROS 2 face is on (comm.ros2.enabled).
  virtual bool ros2_face() const noexcept { return false; }
  /// `<ns>/amcl_pose`: geometry_msgs/PoseWithCovarianceStamped in map_frame.
  virtual core::Status publish_ros_amcl_pose(const AmclPoseSample& /*estimate*/) { return {}; }
  /// `<ns>/odom` (nav_msgs/Odometry, odom_frame -> base_frame) and `/tf` (map_frame ->
  /// odom_frame, odom_frame -> base_frame) from one sample.
  virtual core::Status publish_ros_odometry(const OdometryTfSample& /*odometry*/) { return {}; }
  /// `<ns>/local_costmap/costmap` or `<ns>/global_costmap/costmap`: nav_msgs/OccupancyGrid
  /// in map_frame with Nav2's cost translation (the message buffer is reused per costmap).
  virtual core::Status publish_ros_costmap(RosCostmap /*which*/,
                                           const core::Grid<std::uint8_t>& /*costs*/,
                                           std::int64_t /*stamp_ns*/) {
    return {};
  }
};

/// An operator's side (`amr ctl goto`, `amr ctl robots`, tests): goals out, status in.
class OperatorPort {
 public:
  virtual ~OperatorPort() = default;
  /// Starts listening to `/<robot_id>/status`; `on_status` runs on a listener thread.
  virtual core::Status watch_status(const std::string& robot_id,
                                    std::function<void(const RobotStatusSample&)> on_status) = 0;
  /// Starts listening to `/<robot_id>/pose` (what the robot believes, with its stamp; the
  /// simulator scores localization with it); samples that fail the wire checks are dropped.
  virtual core::Status watch_pose(const std::string& robot_id,
                                  std::function<void(const RobotPoseSample&)> on_pose) = 0;
  /// Starts listening to `/<robot_id>/plan`; plans that fail check_plan() are dropped.
  virtual core::Status watch_plan(const std::string& robot_id,
                                  std::function<void(const PlanSample&)> on_plan) = 0;
  /// Readers of `/<robot_id>/goal` matched so far (0 while the robot is not discovered).
  virtual int goal_readers(const std::string& robot_id) = 0;
  virtual core::Status send_goal(const GoalSample& goal) = 0;
  /// For a lidar driver, a simulator or a test: publishes on `/<robot_id>/scan`.
  virtual core::Status publish_scan(const std::string& robot_id, const ScanSample& scan) = 0;
};

core::Result<std::unique_ptr<DaemonPort>> make_dds_daemon_port(const config::CommConfig& config,
                                                               const std::string& robot_id);
core::Result<std::unique_ptr<OperatorPort>> make_dds_operator_port(
    const config::CommConfig& config, const std::string& name = "amr_operator");

// Converters, validating in both directions (messages name the field and what was expected).
core::Status check_goal(const GoalSample& goal);
core::Status check_status(const RobotStatusSample& status);
core::Status check_scan(const ScanSample& scan);
core::Status check_plan(const PlanSample& plan);

}  // namespace amr::comm
