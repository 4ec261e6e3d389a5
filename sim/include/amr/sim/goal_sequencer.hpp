#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "amr/comm/robot_ops.hpp"
#include "amr/sim/scenario.hpp"

namespace amr::sim {

/// A scenario robot's plan played to a robot that runs elsewhere (`amr sim --world-only`
/// against amrd): each go_to step becomes a goal on `/<robot>/goal`, the step ends when the
/// robot's status says that goal's mission is done; a dwell step is the simulator waiting
/// before it sends the next goal, the robot standing where the previous step left it.
///
/// It only reads status samples and the clock, so it is tested without DDS.
class GoalSequencer {
 public:
  /// `resend_after_s`: a goal that no status has acknowledged this long is sent again (the
  /// first one can go out before the robot's reader has matched).
  GoalSequencer(std::string robot_id, std::vector<PlanStep> plan, double resend_after_s = 2.0);

  /// The goal to send now, if any. `status` is the newest status of the robot (or none yet).
  std::optional<comm::GoalSample> poll(double now_s,
                                       const std::optional<comm::RobotStatusSample>& status);

  bool done() const noexcept { return step_ >= plan_.size(); }
  /// Steps the robot failed (a goal rejected, or its mission ended with a failed step).
  std::size_t failed_steps() const noexcept { return failed_; }
  bool dwelling() const noexcept { return !done() && plan_[step_].kind == PlanStep::Kind::dwell; }
  std::size_t step() const noexcept { return step_; }
  std::size_t steps() const noexcept { return plan_.size(); }
  /// Why the last failed step failed, for the progress line and the log.
  const std::string& last_failure() const noexcept { return last_failure_; }

 private:
  void finish_step(double now_s, bool failed, std::string why = {});

  std::string robot_id_;
  std::vector<PlanStep> plan_;
  double resend_after_s_;
  std::size_t step_ = 0;
  bool step_started_ = false;
  double step_start_s_ = 0.0;
  std::uint64_t seq_ = 0;
  double sent_at_s_ = 0.0;
  bool acknowledged_ = false;
  std::uint32_t failed_before_ = 0;  ///< the robot's failed_steps when it accepted the goal
  std::size_t failed_ = 0;
  std::string last_failure_;
};

}  // namespace amr::sim
