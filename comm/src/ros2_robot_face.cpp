#include "ros2_robot_face.hpp"

#include "ros2_wire.hpp"

namespace amr::comm {

Ros2RobotFace::Ros2RobotFace(std::shared_ptr<Participant> participant,
                             const config::Ros2Config& config, const std::string& robot_id)
    : participant_(std::move(participant)),
      robot_id_(robot_id),
      ns_(namespace_path(config::expand_robot(config.ros_namespace, robot_id))),
      map_frame_(config::expand_robot(config.map_frame, robot_id)),
      odom_frame_(config::expand_robot(config.odom_frame, robot_id)),
      base_frame_(config::expand_robot(config.base_frame, robot_id)),
      scan_mount_{config.scan_mount[0], config.scan_mount[1], config.scan_mount[2]} {}

core::Result<std::unique_ptr<Ros2RobotFace>> Ros2RobotFace::create(
    std::shared_ptr<Participant> participant, const config::Ros2Config& config,
    const std::string& robot_id) {
  std::unique_ptr<Ros2RobotFace> face(new Ros2RobotFace(std::move(participant), config, robot_id));
  auto local = GridWriter::create(face->participant_, Topic::ros_local_costmap, face->ns_);
  if (!local) {
    return local.error();
  }
  face->local_costmap_ = std::move(*local);
  auto global = GridWriter::create(face->participant_, Topic::ros_global_costmap, face->ns_);
  if (!global) {
    return global.error();
  }
  face->global_costmap_ = std::move(*global);
  auto amcl = PoseCovWriter::create(face->participant_, Topic::ros_amcl_pose, face->ns_);
  if (!amcl) {
    return amcl.error();
  }
  face->amcl_pose_ = std::move(*amcl);
  auto odom = OdomWriter::create(face->participant_, Topic::ros_odom, face->ns_);
  if (!odom) {
    return odom.error();
  }
  face->odom_ = std::move(*odom);
  auto tf = TfWriter::create(face->participant_, Topic::ros_tf, face->ns_);
  if (!tf) {
    return tf.error();
  }
  face->tf_ = std::move(*tf);
  return face;
}

Ros2RobotFace::~Ros2RobotFace() {
  // Readers first: their listeners use h_ and statics_.
  scan_.reset();
  tf_static_.reset();
  initialpose_.reset();
  goal_pose_.reset();
}

core::Status Ros2RobotFace::start(const DaemonHandlers& handlers, bool with_scans) {
  h_ = &handlers;
  auto goals = GoalReader::create(participant_, Topic::ros_goal_pose, ns_,
                                  [this](Goal&& m, const SampleMeta&) { on_goal(m); });
  if (!goals) {
    return goals.error();
  }
  goal_pose_ = std::move(*goals);
  auto initial =
      InitialReader::create(participant_, Topic::ros_initialpose, ns_,
                            [this](PoseCov&& m, const SampleMeta&) { on_initial_pose(m); });
  if (!initial) {
    return initial.error();
  }
  initialpose_ = std::move(*initial);
  if (!with_scans) {
    return {};
  }
  // /tf_static before the scan: a transient-local reader has the mounting at once, so the
  // first scans already use it when the broadcaster runs.
  auto statics =
      TfReader::create(participant_, Topic::ros_tf_static, ns_, [this](Tf&& m, const SampleMeta&) {
        const std::lock_guard lock(statics_mutex_);
        statics_.add(m);
      });
  if (!statics) {
    return statics.error();
  }
  tf_static_ = std::move(*statics);
  auto scans = ScanReader::create(participant_, Topic::ros_scan, ns_,
                                  [this](Scan&& m, const SampleMeta&) { on_scan(std::move(m)); });
  if (!scans) {
    return scans.error();
  }
  scan_ = std::move(*scans);
  return {};
}

void Ros2RobotFace::reject(Topic topic, const std::string& reason) const {
  if (h_->on_rejected) {
    h_->on_rejected(Rejection{topic, reason});
  }
}

void Ros2RobotFace::on_goal(const Goal& m) {
  const std::uint64_t seq = kRosGoalSeqBase + ros_goals_.fetch_add(1) + 1;
  auto goal = ros2::goal_of(m, map_frame_);
  if (!goal) {
    if (h_->on_bad_goal) {
      h_->on_bad_goal(seq, goal.error().message);
    }
    return;
  }
  GoalSample g;
  g.robot_id = robot_id_;
  g.seq = seq;
  g.stamp_ns = stamp_of(m.header().stamp());
  g.goal = *goal;
  if (h_->on_goal) {
    h_->on_goal(g);
  }
}

void Ros2RobotFace::on_initial_pose(const PoseCov& m) {
  auto initial = ros2::initial_pose_of(m, map_frame_);
  if (!initial) {
    reject(Topic::ros_initialpose, initial.error().message);
    return;
  }
  if (h_->on_initial_pose) {
    h_->on_initial_pose(initial->pose, initial->covariance);
  }
}

void Ros2RobotFace::on_scan(Scan&& m) {
  ros2::StaticTransforms::Mount mount{scan_mount_, false};
  {
    const std::lock_guard lock(statics_mutex_);
    if (auto from_tf = statics_.mount_in(base_frame_, m.header().frame_id())) {
      mount = *from_tf;
    }
  }
  auto scan = ros2::scan_of(std::move(m), mount.pose, mount.mirrored);
  if (!scan) {
    reject(Topic::ros_scan, scan.error().message);
    return;
  }
  if (h_->on_scan) {
    h_->on_scan(*scan);
  }
}

core::Status Ros2RobotFace::write_failed(Topic topic) const {
  std::string what = "write on ";
  what.append(participant_->topic_name(topic, ns_));
  what.append(" failed");
  return core::make_error(core::ErrorCode::io_error, what);
}

core::Status Ros2RobotFace::publish_amcl_pose(const AmclPoseSample& estimate) {
  ros2::to_amcl_pose(estimate, map_frame_, amcl_msg_);
  return amcl_pose_->write(amcl_msg_) ? core::Status{} : write_failed(Topic::ros_amcl_pose);
}

core::Status Ros2RobotFace::publish_odometry(const OdometryTfSample& odometry) {
  ros2::to_odometry(odometry, odom_frame_, base_frame_, odom_msg_);
  ros2::to_tf(odometry, map_frame_, odom_frame_, base_frame_, tf_msg_);
  const bool odom_ok = odom_->write(odom_msg_);
  const bool tf_ok = tf_->write(tf_msg_);
  if (!odom_ok) {
    return write_failed(Topic::ros_odom);
  }
  return tf_ok ? core::Status{} : write_failed(Topic::ros_tf);
}

core::Status Ros2RobotFace::publish_costmap(RosCostmap which, const core::Grid<std::uint8_t>& costs,
                                            std::int64_t stamp_ns) {
  const bool local = which == RosCostmap::local;
  Grid& msg = local ? local_msg_ : global_msg_;
  to_occupancy_grid(costs, nav2_cost_translation(), map_frame_, stamp_ns, msg);
  GridWriter& w = local ? *local_costmap_ : *global_costmap_;
  return w.write(msg) ? core::Status{}
                      : write_failed(local ? Topic::ros_local_costmap : Topic::ros_global_costmap);
}

}  // namespace amr::comm
