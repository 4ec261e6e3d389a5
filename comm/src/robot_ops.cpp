#include "amr/comm/robot_ops.hpp"

#include <cmath>
#include <map>
#include <mutex>

#include "amr/comm/converters.hpp"
#include "amr/comm/participant.hpp"
#include "amr/comm/typed_pubsub.hpp"
#include "amr/msg/amr_msgsPubSubTypes.h"
#include "amr/msg/ros2_msgsPubSubTypes.h"
#include "field_checks.hpp"
#include "plan_wire.hpp"
#include "ros2_robot_face.hpp"

namespace amr::comm {
namespace {

using checks::check_id;
using checks::invalid;

std::uint64_t unsigned_stamp(std::int64_t v) {
  return static_cast<std::uint64_t>(v < 0 ? 0 : v);
}

msg::Goal to_msg(const GoalSample& g) {
  msg::Goal m;
  m.robot_id(g.robot_id);
  m.seq(g.seq);
  m.stamp_ns(unsigned_stamp(g.stamp_ns));
  m.x_m(g.goal.x);
  m.y_m(g.goal.y);
  m.yaw_rad(g.goal.yaw);
  return m;
}

GoalSample from_msg(const msg::Goal& m) {
  GoalSample g;
  g.robot_id = m.robot_id();
  g.seq = m.seq();
  g.stamp_ns = static_cast<std::int64_t>(m.stamp_ns());
  g.goal = {m.x_m(), m.y_m(), m.yaw_rad()};
  return g;
}

msg::RobotStatus to_msg(const RobotStatusSample& s) {
  msg::RobotStatus m;
  m.robot_id(s.robot_id);
  m.stamp_ns(unsigned_stamp(s.stamp_ns));
  m.state(s.state);
  m.x_m(s.pose.x);
  m.y_m(s.pose.y);
  m.yaw_rad(s.pose.yaw);
  m.v_mps(s.velocity.v);
  m.w_radps(s.velocity.w);
  m.localized(s.localized);
  m.step(s.step);
  m.steps(s.steps);
  m.mission_done(s.mission_done);
  m.failed_steps(s.failed_steps);
  m.waiting_for(s.waiting_for);
  m.safety(s.safety);
  m.stop_reason(s.stop_reason);
  m.faults(s.faults);
  m.last_problem(s.last_problem);
  m.goal_seq(s.goal_seq);
  m.goal_result(s.goal_result);
  m.goal_reason(s.goal_reason);
  m.loc_uncertain(s.loc_uncertain);
  m.loc_std_xy_m(s.loc_std_xy_m);
  m.loc_std_yaw_rad(s.loc_std_yaw_rad);
  m.loc_explained(s.loc_explained);
  m.loc_beams_excluded_fleet(s.loc_beams_excluded_fleet);
  m.malformed(s.malformed);
  return m;
}

RobotStatusSample from_msg(const msg::RobotStatus& m) {
  RobotStatusSample s;
  s.robot_id = m.robot_id();
  s.stamp_ns = static_cast<std::int64_t>(m.stamp_ns());
  s.state = m.state();
  s.pose = {m.x_m(), m.y_m(), m.yaw_rad()};
  s.velocity = {m.v_mps(), m.w_radps()};
  s.localized = m.localized();
  s.step = m.step();
  s.steps = m.steps();
  s.mission_done = m.mission_done();
  s.failed_steps = m.failed_steps();
  s.waiting_for = m.waiting_for();
  s.safety = m.safety();
  s.stop_reason = m.stop_reason();
  s.faults = m.faults();
  s.last_problem = m.last_problem();
  s.goal_seq = m.goal_seq();
  s.goal_result = m.goal_result();
  s.goal_reason = m.goal_reason();
  s.loc_uncertain = m.loc_uncertain();
  s.loc_std_xy_m = m.loc_std_xy_m();
  s.loc_std_yaw_rad = m.loc_std_yaw_rad();
  s.loc_explained = m.loc_explained();
  s.loc_beams_excluded_fleet = m.loc_beams_excluded_fleet();
  s.malformed = m.malformed();
  return s;
}

msg::LaserScan to_msg(const ScanSample& s) {
  msg::LaserScan m;
  m.stamp_ns(unsigned_stamp(s.stamp_ns));
  m.angle_min_rad(s.angle_min_rad);
  m.angle_increment_rad(s.angle_increment_rad);
  m.range_min_m(s.range_min_m);
  m.range_max_m(s.range_max_m);
  m.sensor_x_m(s.sensor_pose.x);
  m.sensor_y_m(s.sensor_pose.y);
  m.sensor_yaw_rad(s.sensor_pose.yaw);
  m.ranges_m(s.ranges_m);
  return m;
}

ScanSample from_msg(msg::LaserScan&& m) {
  ScanSample s;
  s.stamp_ns = static_cast<std::int64_t>(m.stamp_ns());
  s.angle_min_rad = m.angle_min_rad();
  s.angle_increment_rad = m.angle_increment_rad();
  s.range_min_m = m.range_min_m();
  s.range_max_m = m.range_max_m();
  s.sensor_pose = {m.sensor_x_m(), m.sensor_y_m(), m.sensor_yaw_rad()};
  s.ranges_m = std::move(m.ranges_m());
  return s;
}

template <class M, class P>
using WriterPtr = std::unique_ptr<Writer<M, P>>;
template <class M, class P>
using ReaderPtr = std::unique_ptr<Reader<M, P>>;
using PlanWriter = Writer<nav_msgs::msg::dds_::Path_, nav_msgs::msg::dds_::Path_PubSubType>;
using PlanReader = Reader<nav_msgs::msg::dds_::Path_, nav_msgs::msg::dds_::Path_PubSubType>;

class DdsDaemonPort final : public DaemonPort {
 public:
  explicit DdsDaemonPort(std::string robot_id) : robot_id_(std::move(robot_id)) {}

  core::Status init(const config::CommConfig& config) {
    auto p = Participant::create(config, robot_id_ + "_daemon", robot_id_);
    if (!p) {
      return p.error();
    }
    participant_ = *p;
    auto w = Writer<msg::RobotStatus, msg::RobotStatusPubSubType>::create(participant_,
                                                                          Topic::status, robot_id_);
    if (!w) {
      return w.error();
    }
    status_ = std::move(*w);
    auto plan = PlanWriter::create(participant_, Topic::plan, robot_id_);
    if (!plan) {
      return plan.error();
    }
    plan_ = std::move(*plan);
    if (config.ros2.enabled) {
      auto face = Ros2RobotFace::create(participant_, config.ros2, robot_id_);
      if (!face) {
        return face.error();
      }
      face_ = std::move(*face);
    }
    return {};
  }

  core::Status start(DaemonHandlers handlers, bool with_scans) override {
    h_ = std::move(handlers);
    auto on_goal = [this](msg::Goal&& m, const SampleMeta&) {
      GoalSample g = from_msg(m);
      core::Status ok = check_goal(g);
      if (ok && g.robot_id != robot_id_) {
        ok = invalid("goal.robot_id: \"" + g.robot_id + "\" on the goal topic of " + robot_id_);
      }
      if (!ok) {
        if (h_.on_bad_goal) {
          h_.on_bad_goal(g.seq, ok.error().message);
        }
        return;
      }
      if (h_.on_goal) {
        h_.on_goal(g);
      }
    };
    auto goals = Reader<msg::Goal, msg::GoalPubSubType>::create(participant_, Topic::goal,
                                                                robot_id_, on_goal);
    if (!goals) {
      return goals.error();
    }
    goal_ = std::move(*goals);
    if (with_scans) {
      auto on_scan = [this](msg::LaserScan&& m, const SampleMeta&) {
        if (m.ranges_m().size() > kMaxScanBeams) {
          if (h_.on_rejected) {
            h_.on_rejected(
                Rejection{Topic::scan, "scan.ranges_m: " + std::to_string(m.ranges_m().size()) +
                                           " beams, at most " + std::to_string(kMaxScanBeams)});
          }
          return;
        }
        ScanSample s = from_msg(std::move(m));
        if (auto ok = check_scan(s); !ok) {
          if (h_.on_rejected) {
            h_.on_rejected(Rejection{Topic::scan, ok.error().message});
          }
          return;
        }
        if (h_.on_scan) {
          h_.on_scan(s);
        }
      };
      auto scans = Reader<msg::LaserScan, msg::LaserScanPubSubType>::create(
          participant_, Topic::scan, robot_id_, on_scan);
      if (!scans) {
        return scans.error();
      }
      scan_ = std::move(*scans);
    }
    if (face_) {
      return face_->start(h_, with_scans);
    }
    return {};
  }

  core::Status publish_status(const RobotStatusSample& s) override {
    if (auto ok = check_status(s); !ok) {
      return ok;
    }
    if (s.robot_id != robot_id_) {
      return invalid("status of \"" + s.robot_id + "\" sent by " + robot_id_);
    }
    if (!status_->write(to_msg(s))) {
      return core::make_error(core::ErrorCode::io_error,
                              "write on " + dds_name(Topic::status, robot_id_) + " failed");
    }
    return {};
  }

  core::Status publish_plan(const PlanSample& p) override {
    if (auto ok = check_plan(p); !ok) {
      return ok;
    }
    if (p.robot_id != robot_id_) {
      return invalid("plan of \"" + p.robot_id + "\" sent by " + robot_id_);
    }
    if (!plan_->write(to_ros_path(p))) {
      return core::make_error(core::ErrorCode::io_error,
                              "write on " + dds_name(Topic::plan, robot_id_) + " failed");
    }
    return {};
  }

  bool ros2_face() const noexcept override { return face_ != nullptr; }

  core::Status publish_ros_amcl_pose(const AmclPoseSample& estimate) override {
    return face_ ? face_->publish_amcl_pose(estimate) : core::Status{};
  }

  core::Status publish_ros_odometry(const OdometryTfSample& odometry) override {
    return face_ ? face_->publish_odometry(odometry) : core::Status{};
  }

  core::Status publish_ros_costmap(RosCostmap which, const core::Grid<std::uint8_t>& costs,
                                   std::int64_t stamp_ns) override {
    return face_ ? face_->publish_costmap(which, costs, stamp_ns) : core::Status{};
  }

  ~DdsDaemonPort() override {
    // Readers first: their listeners use h_.
    goal_.reset();
    scan_.reset();
    face_.reset();
  }

 private:
  std::string robot_id_;
  std::shared_ptr<Participant> participant_;
  DaemonHandlers h_;
  WriterPtr<msg::RobotStatus, msg::RobotStatusPubSubType> status_;
  std::unique_ptr<PlanWriter> plan_;
  ReaderPtr<msg::Goal, msg::GoalPubSubType> goal_;
  ReaderPtr<msg::LaserScan, msg::LaserScanPubSubType> scan_;
  std::unique_ptr<Ros2RobotFace> face_;  ///< comm.ros2.enabled only
};

class DdsOperatorPort final : public OperatorPort {
 public:
  core::Status init(const config::CommConfig& config, const std::string& name) {
    auto p = Participant::create(config, name);
    if (!p) {
      return p.error();
    }
    participant_ = *p;
    return {};
  }

  core::Status watch_status(const std::string& robot_id,
                            std::function<void(const RobotStatusSample&)> on_status) override {
    if (auto ok = check_id(robot_id, "robot id"); !ok) {
      return ok;
    }
    auto cb = [robot_id, on_status = std::move(on_status)](msg::RobotStatus&& m,
                                                           const SampleMeta&) {
      const RobotStatusSample s = from_msg(m);
      // Another robot's status on this robot's topic is an impostor (as for poses).
      if (s.robot_id == robot_id && check_status(s) && on_status) {
        on_status(s);
      }
    };
    auto r = Reader<msg::RobotStatus, msg::RobotStatusPubSubType>::create(
        participant_, Topic::status, robot_id, std::move(cb));
    if (!r) {
      return r.error();
    }
    const std::lock_guard lock(mutex_);
    status_readers_.push_back(std::move(*r));
    return {};
  }

  core::Status watch_pose(const std::string& robot_id,
                          std::function<void(const RobotPoseSample&)> on_pose) override {
    if (auto ok = check_id(robot_id, "robot id"); !ok) {
      return ok;
    }
    auto cb = [robot_id, on_pose = std::move(on_pose)](msg::RobotPose&& m, const SampleMeta&) {
      const auto p = comm::from_msg(m);
      if (p && p->robot_id == robot_id && on_pose) {
        on_pose(*p);
      }
    };
    auto r = Reader<msg::RobotPose, msg::RobotPosePubSubType>::create(participant_, Topic::pose,
                                                                      robot_id, std::move(cb));
    if (!r) {
      return r.error();
    }
    const std::lock_guard lock(mutex_);
    pose_readers_.push_back(std::move(*r));
    return {};
  }

  core::Status watch_plan(const std::string& robot_id,
                          std::function<void(const PlanSample&)> on_plan) override {
    if (auto ok = check_id(robot_id, "robot id"); !ok) {
      return ok;
    }
    auto cb = [robot_id, on_plan = std::move(on_plan)](nav_msgs::msg::dds_::Path_&& m,
                                                       const SampleMeta&) {
      if (m.poses().size() > kMaxPlanPoses) {
        return;  // not converted: its size alone is the reason
      }
      const PlanSample p = from_ros_path(m, robot_id);
      if (check_plan(p) && on_plan) {
        on_plan(p);
      }
    };
    auto r = PlanReader::create(participant_, Topic::plan, robot_id, std::move(cb));
    if (!r) {
      return r.error();
    }
    const std::lock_guard lock(mutex_);
    plan_readers_.push_back(std::move(*r));
    return {};
  }

  int goal_readers(const std::string& robot_id) override {
    auto w = goal_writer(robot_id);
    return w ? (*w)->matched() : 0;
  }

  core::Status send_goal(const GoalSample& goal) override {
    if (auto ok = check_goal(goal); !ok) {
      return ok;
    }
    auto w = goal_writer(goal.robot_id);
    if (!w) {
      return w.error();
    }
    if (!(*w)->write(to_msg(goal))) {
      return core::make_error(core::ErrorCode::io_error,
                              "write on " + dds_name(Topic::goal, goal.robot_id) + " failed");
    }
    return {};
  }

  core::Status publish_scan(const std::string& robot_id, const ScanSample& scan) override {
    if (auto ok = check_id(robot_id, "robot id"); !ok) {
      return ok;
    }
    if (auto ok = check_scan(scan); !ok) {
      return ok;
    }
    const std::lock_guard lock(mutex_);
    auto& w = scan_writers_[robot_id];
    if (!w) {
      auto made = Writer<msg::LaserScan, msg::LaserScanPubSubType>::create(participant_,
                                                                           Topic::scan, robot_id);
      if (!made) {
        scan_writers_.erase(robot_id);
        return made.error();
      }
      w = std::move(*made);
    }
    if (!w->write(to_msg(scan))) {
      return core::make_error(
          core::ErrorCode::io_error,
          "write on " + participant_->topic_name(Topic::scan, robot_id) + " failed");
    }
    return {};
  }

  ~DdsOperatorPort() override {
    const std::lock_guard lock(mutex_);
    status_readers_.clear();
    pose_readers_.clear();
    plan_readers_.clear();
  }

 private:
  using GoalWriter = Writer<msg::Goal, msg::GoalPubSubType>;

  core::Result<GoalWriter*> goal_writer(const std::string& robot_id) {
    if (auto ok = check_id(robot_id, "goal.robot_id"); !ok) {
      return ok.error();
    }
    const std::lock_guard lock(mutex_);
    auto& w = goal_writers_[robot_id];
    if (!w) {
      auto made = GoalWriter::create(participant_, Topic::goal, robot_id);
      if (!made) {
        goal_writers_.erase(robot_id);
        return made.error();
      }
      w = std::move(*made);
    }
    return w.get();
  }

  std::shared_ptr<Participant> participant_;
  std::mutex mutex_;
  std::map<std::string, std::unique_ptr<GoalWriter>> goal_writers_;
  std::map<std::string, WriterPtr<msg::LaserScan, msg::LaserScanPubSubType>> scan_writers_;
  std::vector<ReaderPtr<msg::RobotStatus, msg::RobotStatusPubSubType>> status_readers_;
  std::vector<ReaderPtr<msg::RobotPose, msg::RobotPosePubSubType>> pose_readers_;
  std::vector<std::unique_ptr<PlanReader>> plan_readers_;
};

}  // namespace

core::Result<std::unique_ptr<DaemonPort>> make_dds_daemon_port(const config::CommConfig& config,
                                                               const std::string& robot_id) {
  if (auto ok = check_id(robot_id, "robot id"); !ok) {
    return ok.error();
  }
  auto port = std::make_unique<DdsDaemonPort>(robot_id);
  if (auto s = port->init(config); !s) {
    return s.error();
  }
  return std::unique_ptr<DaemonPort>(std::move(port));
}

core::Result<std::unique_ptr<OperatorPort>> make_dds_operator_port(const config::CommConfig& config,
                                                                   const std::string& name) {
  auto port = std::make_unique<DdsOperatorPort>();
  if (auto s = port->init(config, name); !s) {
    return s.error();
  }
  return std::unique_ptr<OperatorPort>(std::move(port));
}

}  // namespace amr::comm
