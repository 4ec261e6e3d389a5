#include "amr/robot/operator_feed.hpp"

#include <algorithm>
#include <chrono>

namespace amr::robot {
namespace {

constexpr core::Nanoseconds kStatusPeriod = std::chrono::milliseconds(500);
constexpr core::Nanoseconds kPlanMinPeriod = std::chrono::milliseconds(500);

bool same_poses(const std::vector<core::Pose2>& a, const std::vector<core::Pose2>& b) {
  return std::equal(a.begin(), a.end(), b.begin(), b.end(),
                    [](const core::Pose2& p, const core::Pose2& q) {
                      return p.x == q.x && p.y == q.y && p.yaw == q.yaw;
                    });
}

}  // namespace

bool OperatorFeed::status_changed(const comm::RobotStatusSample& a,
                                  const comm::RobotStatusSample& b) {
  return a.state != b.state || a.step != b.step || a.steps != b.steps ||
         a.malformed.empty() != b.malformed.empty() || a.mission_done != b.mission_done ||
         a.waiting_for != b.waiting_for || a.safety != b.safety || a.faults != b.faults ||
         a.goal_seq != b.goal_seq || a.goal_result != b.goal_result ||
         a.last_problem != b.last_problem || a.loc_uncertain != b.loc_uncertain;
}

std::optional<comm::RobotStatusSample> OperatorFeed::send_status(comm::RobotStatusSample sample,
                                                                 core::Nanoseconds now,
                                                                 std::string& problem) {
  const bool changed = !published_ || status_changed(*published_, sample);
  if (!changed && now - last_status_ < kStatusPeriod) {
    return std::nullopt;
  }
  if (auto ok = port_.publish_status(sample); !ok && !status_failed_) {
    problem = "status not published: " + ok.error().message;
    status_failed_ = true;
  }
  last_status_ = now;
  std::optional<comm::RobotStatusSample> before = std::move(published_);
  published_ = std::move(sample);
  return changed ? before : std::nullopt;
}

void OperatorFeed::send_plan(const std::string& robot_id, const planning::GlobalPlan& plan,
                             core::Nanoseconds now, std::int64_t stamp_ns, std::string& problem) {
  if ((plan_sent_ && same_poses(plan.poses, plan_.poses)) ||
      (plan_sent_ && now - last_plan_ < kPlanMinPeriod)) {
    return;
  }
  plan_.robot_id = robot_id;
  plan_.stamp_ns = stamp_ns;
  plan_.poses = plan.poses;
  if (auto ok = port_.publish_plan(plan_); !ok && !plan_failed_) {
    problem = "plan not published: " + ok.error().message;
    plan_failed_ = true;
  }
  plan_sent_ = true;
  last_plan_ = now;
}

}  // namespace amr::robot
