#include "amr/robot/ros2_feed.hpp"

#include <Eigen/Core>
#include <cmath>

namespace amr::robot {

// ---- Ros2Feed ----------------------------------------------------------------------------------

namespace {

core::Nanoseconds period_of(double rate_hz) {
  return rate_hz > 0.0 && std::isfinite(rate_hz) ? core::from_seconds(1.0 / rate_hz)
                                                 : core::Nanoseconds{0};
}

}  // namespace

Ros2Feed::Ros2Feed(const config::Ros2Config& config)
    : tf_period_(period_of(config.tf_rate_hz)),
      costmap_period_(period_of(config.costmap_rate_hz)) {}

std::string Ros2Feed::publish(RobotNode& node, comm::DaemonPort& port, core::Nanoseconds now) {
  std::string problem;
  const std::int64_t stamp_ns = now.count() + node.stamp_offset_ns();
  const LocalizationEstimate e = node.estimate();
  if (e.valid && e.updates != amcl_seen_) {
    amcl_seen_ = e.updates;
    comm::AmclPoseSample s;
    // The start pose has no update time (step clock 0): it is stamped when it goes out.
    s.stamp_ns = e.stamp.count() > 0 ? e.stamp.count() + node.stamp_offset_ns() : stamp_ns;
    s.pose = e.pose;
    s.covariance = e.covariance;
    if (auto ok = port.publish_ros_amcl_pose(s); !ok) {
      problem = ok.error().message;
    }
    ++counts_.amcl_pose;
  }
  // An absolute schedule (next += period) with a twentieth of a period of slack (5 ms at
  // 10 Hz): the planning thread wakes a little late by varying amounts, and at tf_rate_hz =
  // the planning rate a strict `now >= next` would skip every other cycle. The schedule never
  // runs ahead, so the mean rate stays tf_rate_hz; a thread slower than the rate resyncs.
  if (tf_period_.count() > 0 && (!tf_started_ || now + tf_period_ / 20 >= next_tf_)) {
    next_tf_ =
        tf_started_ && next_tf_ + tf_period_ > now ? next_tf_ + tf_period_ : now + tf_period_;
    tf_started_ = true;
    const control::ControlOutputs out = node.control_outputs();
    comm::OdometryTfSample s;
    s.stamp_ns = stamp_ns;
    s.odom_pose = out.odometry.pose;
    s.twist = out.odometry.velocity;
    s.map_from_odom = e.map_from_odom;
    if (auto ok = port.publish_ros_odometry(s); !ok) {
      problem = ok.error().message;
    }
    ++counts_.odometry;
  }
  if (costmap_period_.count() > 0) {
    publish_costmap(node.local_costmap(), local_, port, now, stamp_ns, problem);
    publish_costmap(node.global_costmap(), global_, port, now, stamp_ns, problem);
  }
  return problem;
}

void Ros2Feed::publish_costmap(costmap::LayeredCostmap& costmap, Costmap& state,
                               comm::DaemonPort& port, core::Nanoseconds now, std::int64_t stamp_ns,
                               std::string& problem) {
  // The version is a cheap poll; only a new snapshot is acquired and converted. Strict
  // spacing here (no slack): "at most costmap_rate_hz" holds between any two messages.
  const std::uint64_t version = costmap.snapshots().latest_version();
  if (version == 0 || version == state.seen || now < state.next) {
    return;
  }
  const costmap::SnapshotHandle snapshot = costmap.acquire();
  if (!snapshot || snapshot->version() == 0) {
    return;
  }
  state.seen = snapshot->version();
  state.next = now + costmap_period_;
  if (auto ok = port.publish_ros_costmap(state.which, snapshot->costs(), stamp_ns); !ok) {
    problem = ok.error().message;
  }
  ++(state.which == comm::RosCostmap::local ? counts_.local_costmap : counts_.global_costmap);
}

std::optional<InitialPoseOutcome> Ros2Feed::initial_pose_outcome(const RobotNode& node) {
  const LocalizationEstimate e = node.estimate();
  if (e.initial_pose_seq == initial_pose_seen_) {
    return std::nullopt;
  }
  initial_pose_seen_ = e.initial_pose_seq;
  return InitialPoseOutcome{e.initial_pose_seq, e.initial_pose_ok, e.pose};
}

}  // namespace amr::robot
