// RobotNode's estimate and initial pose, between the localization thread and the others (kept
// apart from robot_node.cpp, which holds the steps).
#include <Eigen/Core>

#include "amr/robot/robot_node.hpp"

namespace amr::robot {

std::uint64_t RobotNode::request_initial_pose(const core::Pose2& pose,
                                              const std::array<double, 9>& covariance) {
  const std::lock_guard lock(initial_pose_mutex_);
  const std::uint64_t seq = ++initial_pose_requests_;
  initial_pose_.write({pose, covariance, seq});
  return seq;
}

/// Localization thread, at the start of on_scan() / on_no_scan(). Lock-free and no
/// allocation: a SeqLock read, Amcl::set_initial_pose (sized at construction) and a SeqLock
/// write. The request's covariance was checked on arrival; should AMCL still refuse it (not
/// positive semi-definite after rounding), its state stays and the estimate says so (that
/// refusal's error message is then the one allocation).
void RobotNode::take_initial_pose(const core::Pose2& odom, core::Nanoseconds now) noexcept {
  const InitialPoseRequest r = initial_pose_.read();
  if (r.seq == initial_pose_taken_) {
    return;
  }
  initial_pose_taken_ = r.seq;
  Eigen::Matrix3d cov;
  for (int i = 0; i < 9; ++i) {
    cov(i / 3, i % 3) = r.covariance[static_cast<std::size_t>(i)];
  }
  const bool ok = static_cast<bool>(amcl_->set_initial_pose(r.pose, cov));
  Estimate e = estimate_.read();
  e.initial_pose_seq = r.seq;
  e.initial_pose_ok = ok;
  if (!ok) {
    estimate_.write(e);
    return;
  }
  health_.write(amcl_->health());
  // The odom frame moves so that the robot stands where the operator put it, at once: the
  // costmaps and the planner see the new pose before the next scan is weighed.
  e.map_from_odom = core::compose(r.pose, core::inverse(odom));
  e.valid = true;
  e.pose = r.pose;
  e.covariance = r.covariance;
  ++e.updates;
  e.stamp = now;
  estimate_.write(e);
}

/// Localization thread: no allocation, no lock.
void RobotNode::publish_estimate(Estimate& e, const core::Pose2& odom,
                                 core::Nanoseconds now) noexcept {
  const localization::PoseEstimate& a = amcl_->estimate();
  e.map_from_odom = core::compose(a.pose, core::inverse(odom));
  e.valid = true;
  e.pose = a.pose;
  for (int i = 0; i < 9; ++i) {
    e.covariance[static_cast<std::size_t>(i)] = a.covariance(i / 3, i % 3);
  }
  ++e.updates;
  e.stamp = now;
  estimate_.write(e);
}

}  // namespace amr::robot
