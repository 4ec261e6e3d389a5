#pragma once
// The robot's ROS 2 face (comm.ros2.enabled): ROS 2 types on ROS 2 names on the DaemonPort's
// own participant, so rviz2 and ROS 2 tools see and drive the robot with no bridge. The port
// owns one while the face is on; with it off none of these readers or writers exists.
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "amr/comm/participant.hpp"
#include "amr/comm/robot_ops.hpp"
#include "amr/comm/typed_pubsub.hpp"
#include "amr/config/ros2_config.hpp"
#include "amr/msg/ros2_msgsPubSubTypes.h"
#include "ros2_robot_convert.hpp"

namespace amr::comm {

class Ros2RobotFace {
 public:
  /// Start-up: the writers (amcl_pose, odom, /tf, both costmaps) on `participant`.
  static core::Result<std::unique_ptr<Ros2RobotFace>> create(
      std::shared_ptr<Participant> participant, const config::Ros2Config& config,
      const std::string& robot_id);
  ~Ros2RobotFace();
  Ros2RobotFace(const Ros2RobotFace&) = delete;
  Ros2RobotFace& operator=(const Ros2RobotFace&) = delete;

  /// The readers: goal_pose and initialpose; with `with_scans` also `<ns>/scan` and
  /// `/tf_static` (the scan's mounting). `handlers` outlives this face (the port's).
  core::Status start(const DaemonHandlers& handlers, bool with_scans);

  // One publishing thread at a time (amrd: the planning thread); the messages are reused.
  core::Status publish_amcl_pose(const AmclPoseSample& estimate);
  core::Status publish_odometry(const OdometryTfSample& odometry);
  core::Status publish_costmap(RosCostmap which, const core::Grid<std::uint8_t>& costs,
                               std::int64_t stamp_ns);

  /// `<ns>` as the topic names take it ("amr_a"), and the frames, {robot} expanded.
  const std::string& ns() const noexcept { return ns_; }
  const std::string& map_frame() const noexcept { return map_frame_; }
  const std::string& odom_frame() const noexcept { return odom_frame_; }
  const std::string& base_frame() const noexcept { return base_frame_; }

 private:
  using Grid = nav_msgs::msg::dds_::OccupancyGrid_;
  using GridWriter = Writer<Grid, nav_msgs::msg::dds_::OccupancyGrid_PubSubType>;
  using PoseCov = geometry_msgs::msg::dds_::PoseWithCovarianceStamped_;
  using PoseCovWriter =
      Writer<PoseCov, geometry_msgs::msg::dds_::PoseWithCovarianceStamped_PubSubType>;
  using Odom = nav_msgs::msg::dds_::Odometry_;
  using OdomWriter = Writer<Odom, nav_msgs::msg::dds_::Odometry_PubSubType>;
  using Tf = tf2_msgs::msg::dds_::TFMessage_;
  using TfWriter = Writer<Tf, tf2_msgs::msg::dds_::TFMessage_PubSubType>;
  using TfReader = Reader<Tf, tf2_msgs::msg::dds_::TFMessage_PubSubType>;
  using Scan = sensor_msgs::msg::dds_::LaserScan_;
  using ScanReader = Reader<Scan, sensor_msgs::msg::dds_::LaserScan_PubSubType>;
  using Goal = geometry_msgs::msg::dds_::PoseStamped_;
  using GoalReader = Reader<Goal, geometry_msgs::msg::dds_::PoseStamped_PubSubType>;
  using InitialReader =
      Reader<PoseCov, geometry_msgs::msg::dds_::PoseWithCovarianceStamped_PubSubType>;

  Ros2RobotFace(std::shared_ptr<Participant> participant, const config::Ros2Config& config,
                const std::string& robot_id);
  void on_goal(const Goal& m);
  void on_initial_pose(const PoseCov& m);
  void on_scan(Scan&& m);
  void reject(Topic topic, const std::string& reason) const;
  core::Status write_failed(Topic topic) const;

  std::shared_ptr<Participant> participant_;
  std::string robot_id_;
  std::string ns_;
  std::string map_frame_;
  std::string odom_frame_;
  std::string base_frame_;
  core::Pose2 scan_mount_{};
  const DaemonHandlers* h_ = nullptr;
  std::atomic<std::uint64_t> ros_goals_{0};  ///< goal_pose samples so far (seq offset)

  std::unique_ptr<GridWriter> local_costmap_;
  std::unique_ptr<GridWriter> global_costmap_;
  std::unique_ptr<PoseCovWriter> amcl_pose_;
  std::unique_ptr<OdomWriter> odom_;
  std::unique_ptr<TfWriter> tf_;
  Grid local_msg_;
  Grid global_msg_;
  PoseCov amcl_msg_;
  Odom odom_msg_;
  Tf tf_msg_;

  // /tf_static listener vs the scan listener: a map of a few frames, held for a lookup.
  mutable std::mutex statics_mutex_;
  ros2::StaticTransforms statics_;

  std::unique_ptr<GoalReader> goal_pose_;
  std::unique_ptr<InitialReader> initialpose_;
  std::unique_ptr<TfReader> tf_static_;
  std::unique_ptr<ScanReader> scan_;
};

}  // namespace amr::comm
