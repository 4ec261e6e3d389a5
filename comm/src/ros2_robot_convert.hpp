#pragma once
// The robot's ROS 2 face, message by message (ros2_msgs.idl <-> the DaemonPort's samples):
// pure functions, so the tests check the layouts without a participant. Outputs fill a
// caller's message (its strings and sequences reused); inputs validate and say why not, naming
// the ROS 2 field and what was expected.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>

#include "amr/comm/robot_ops.hpp"
#include "amr/core/result.hpp"
#include "amr/msg/ros2_msgs.h"

namespace amr::comm::ros2 {

/// The 6x6 row-major covariance of geometry_msgs/PoseWithCovariance (x, y, z, rot x, rot y,
/// rot z) holding a planar one: xx at 0, xy at 1 and 6, yy at 7, x-yaw at 5 and 30, y-yaw at
/// 11 and 31, yaw-yaw at 35, every other entry 0.
std::array<double, 36> covariance6(const PlanarCovariance& c);
/// The planar part of a 6x6 covariance (the inverse of covariance6 on its entries).
PlanarCovariance covariance3(const std::array<double, 36>& c);

/// `frame` without a leading '/' (tf2 refuses it; old drivers still send "/laser").
std::string_view bare_frame(std::string_view frame) noexcept;

void to_amcl_pose(const AmclPoseSample& in, const std::string& map_frame,
                  geometry_msgs::msg::dds_::PoseWithCovarianceStamped_& out);
/// nav_msgs/Odometry: header odom_frame, child base_frame, pose in the odom frame, twist in
/// the base frame (linear.x, angular.z); covariances 0 (unknown).
void to_odometry(const OdometryTfSample& in, const std::string& odom_frame,
                 const std::string& base_frame, nav_msgs::msg::dds_::Odometry_& out);
/// tf2_msgs/TFMessage with two transforms: map_frame -> odom_frame (map_from_odom), then
/// odom_frame -> base_frame (odom_pose); both with the sample's stamp.
void to_tf(const OdometryTfSample& in, const std::string& map_frame, const std::string& odom_frame,
           const std::string& base_frame, tf2_msgs::msg::dds_::TFMessage_& out);

/// A ROS 2 LaserScan as our scan, mounted at `mount`: angle_min, angle_increment, range_min,
/// range_max and ranges as sent (NaN and +-inf kept: no measurement / no return, as
/// ScanSample means them), header.stamp as stamp_ns; then check_scan(). `in.ranges` is moved.
/// `mirrored`: the lidar is mounted upside down (a /tf_static mounting tilted past 90 degrees):
/// its beams sweep the other way round in the base frame, so the ranges are reversed and
/// angle_min becomes -(angle_min + (n - 1) increment).
core::Result<ScanSample> scan_of(sensor_msgs::msg::dds_::LaserScan_&& in, const core::Pose2& mount,
                                 bool mirrored = false);
/// rviz2's goal: a finite pose with a non-zero quaternion in `map_frame`.
core::Result<core::Pose2> goal_of(const geometry_msgs::msg::dds_::PoseStamped_& in,
                                  const std::string& map_frame);
/// [m^2] the largest x / y variance of an initial pose (a 100 m standard deviation: a whole site).
inline constexpr double kMaxInitialVarianceXy = 1e4;
/// [rad^2] the largest yaw variance ((2 pi)^2: any heading).
inline constexpr double kMaxInitialVarianceYaw =
    4.0 * 3.14159265358979323846 * 3.14159265358979323846;

struct InitialPose {
  core::Pose2 pose{};
  PlanarCovariance covariance{};
};
/// rviz2's pose estimate: `map_frame`, finite, variances > 0 and a positive semi-definite
/// planar covariance (what Amcl::set_initial_pose takes); xy / x-yaw / y-yaw symmetrised.
core::Result<InitialPose> initial_pose_of(
    const geometry_msgs::msg::dds_::PoseWithCovarianceStamped_& in, const std::string& map_frame);

/// The static transforms seen on `/tf_static` (planar part: x, y, yaw; z, roll and pitch are
/// dropped), to mount a ROS 2 scan on the base. Chains are followed (base_link -> laser_mount
/// -> laser), up to kMaxHops. Not thread-safe: the face guards it.
class StaticTransforms {
 public:
  static constexpr std::size_t kMaxFrames = 256;  ///< more distinct child frames are ignored
  static constexpr int kMaxHops = 8;
  /// Keeps each finite transform (a newer one for a child frame replaces the older).
  void add(const tf2_msgs::msg::dds_::TFMessage_& msg);
  /// The pose of `frame` in `base_frame`, when a chain of static transforms links them.
  std::optional<core::Pose2> pose_in(std::string_view base_frame, std::string_view frame) const;
  /// A lidar's mounting: its planar pose in the base, and whether the chain turns it upside down
  /// (an odd number of links tilted past 90 degrees: roll or pitch of pi under an AMR's deck).
  struct Mount {
    core::Pose2 pose{};
    bool mirrored = false;
  };
  std::optional<Mount> mount_in(std::string_view base_frame, std::string_view frame) const;
  /// [chars] longer frame ids are not kept (a frame id is a short name).
  static constexpr std::size_t kMaxFrameIdLength = 256;
  std::size_t size() const noexcept { return parents_.size(); }

 private:
  struct Link {
    std::string parent;
    core::Pose2 parent_from_child{};
    bool flipped = false;  ///< tilted past 90 degrees: the child's xy plane is mirrored
  };
  std::unordered_map<std::string, Link> parents_;  ///< by child frame
};

}  // namespace amr::comm::ros2
