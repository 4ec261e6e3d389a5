#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "amr/comm/robot_ops.hpp"
#include "amr/config/ros2_config.hpp"
#include "amr/core/clock.hpp"
#include "amr/robot/robot_node.hpp"

namespace amr::robot {

/// What became of an initial pose request (RobotNode::request_initial_pose()).
struct InitialPoseOutcome {
  std::uint64_t seq = 0;
  bool accepted = false;  ///< false: AMCL refused the covariance (state untouched)
  core::Pose2 pose{};     ///< the estimate after it (map frame)
};

/// The robot's side of the ROS 2 face (comm.ros2.enabled): once per planning cycle it hands
/// the DaemonPort what rviz2 shows.
///   amcl_pose  on each new AMCL estimate (RobotNode::estimate().updates)
///   odom, /tf  at tf_rate_hz: odometry and map -> odom -> base; when the planning thread
///              runs slower than tf_rate_hz (10 Hz by default) it is the planning rate
///   costmaps   each at most costmap_rate_hz, and only when its snapshot version changed
///              (0 Hz: never)
/// Planning thread only; nothing here runs on the control loop. Converting a costmap fills a
/// reused message (no allocation once it has the grid's size).
class Ros2Feed {
 public:
  explicit Ros2Feed(const config::Ros2Config& config);

  /// Planning thread: publishes what is due at `now` (the step clock; stamps add the node's
  /// stamp_offset_ns). Returns the last failure ("" when everything went out).
  std::string publish(RobotNode& node, comm::DaemonPort& port, core::Nanoseconds now);
  /// Planning thread: a request the localization thread took since the last call.
  std::optional<InitialPoseOutcome> initial_pose_outcome(const RobotNode& node);

  struct Counts {
    std::uint64_t amcl_pose = 0;
    std::uint64_t odometry = 0;  ///< odom + /tf pairs
    std::uint64_t local_costmap = 0;
    std::uint64_t global_costmap = 0;
  };
  const Counts& counts() const noexcept { return counts_; }

 private:
  struct Costmap {
    comm::RosCostmap which;
    std::uint64_t seen = 0;  ///< snapshot version last published
    core::Nanoseconds next{0};
  };
  void publish_costmap(costmap::LayeredCostmap& costmap, Costmap& state, comm::DaemonPort& port,
                       core::Nanoseconds now, std::int64_t stamp_ns, std::string& problem);

  core::Nanoseconds tf_period_{0};       ///< 0: never
  core::Nanoseconds costmap_period_{0};  ///< 0: never
  core::Nanoseconds next_tf_{0};
  bool tf_started_ = false;
  std::uint64_t amcl_seen_ = 0;
  std::uint64_t initial_pose_seen_ = 0;
  Costmap local_{comm::RosCostmap::local};
  Costmap global_{comm::RosCostmap::global};
  Counts counts_;
};

}  // namespace amr::robot
