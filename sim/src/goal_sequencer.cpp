#include "amr/sim/goal_sequencer.hpp"

namespace amr::sim {

GoalSequencer::GoalSequencer(std::string robot_id, std::vector<PlanStep> plan,
                             double resend_after_s)
    : robot_id_(std::move(robot_id)), plan_(std::move(plan)), resend_after_s_(resend_after_s) {}

void GoalSequencer::finish_step(double now_s, bool failed, std::string why) {
  if (failed) {
    ++failed_;
    last_failure_ = std::move(why);
  }
  ++step_;
  step_started_ = false;
  step_start_s_ = now_s;
}

std::optional<comm::GoalSample> GoalSequencer::poll(
    double now_s, const std::optional<comm::RobotStatusSample>& status) {
  // A dwell that ends lets the next goal go out in the same call.
  while (!done()) {
    const PlanStep& s = plan_[step_];
    if (!step_started_) {
      step_started_ = true;
      step_start_s_ = now_s;
      if (s.kind == PlanStep::Kind::go_to) {
        ++seq_;
        acknowledged_ = false;
        sent_at_s_ = now_s;
        return comm::GoalSample{robot_id_, seq_, 0, s.goal};
      }
    }
    if (s.kind == PlanStep::Kind::dwell) {
      if (now_s - step_start_s_ + 1e-9 < s.dwell_s) {
        return std::nullopt;
      }
      finish_step(now_s, false);
      continue;
    }
    // go_to: only a status that echoes this goal's seq says anything about it.
    if (!status || status->goal_seq != seq_) {
      if (!acknowledged_ && now_s - sent_at_s_ >= resend_after_s_) {
        sent_at_s_ = now_s;
        return comm::GoalSample{robot_id_, seq_, 0, s.goal};
      }
      return std::nullopt;
    }
    if (status->goal_result == "rejected") {
      finish_step(now_s, true,
                  "goal " + std::to_string(seq_) + " rejected: " + status->goal_reason);
      continue;
    }
    if (!acknowledged_) {
      acknowledged_ = true;
      failed_before_ = status->failed_steps;
    }
    if (!status->mission_done) {
      return std::nullopt;
    }
    const bool failed = status->failed_steps > failed_before_;
    finish_step(now_s, failed,
                failed ? "goal " + std::to_string(seq_) + " failed: " + status->last_problem
                       : std::string{});
  }
  return std::nullopt;
}

}  // namespace amr::sim
