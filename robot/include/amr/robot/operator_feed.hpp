#pragma once

#include <optional>
#include <string>
#include <vector>

#include "amr/comm/robot_ops.hpp"
#include "amr/core/clock.hpp"
#include "amr/planning/global_plan.hpp"

namespace amr::robot {

/// A robot's status and plan for operators (amrd, and the simulator over Fast DDS, so the
/// dashboard and `amr ctl robots` see simulated robots like real ones). Planning thread only.
///
/// Status goes out at once on a change an operator acts on (state, step, what it waits for,
/// safety, faults, goal decision, problem), else every 500 ms; the plan when its poses
/// changed, at most every 500 ms (a robot that replans each cycle does not flood the wire).
class OperatorFeed {
 public:
  explicit OperatorFeed(comm::DaemonPort& port) : port_(port) {}

  /// Sends `sample` when due. Returns the status published before it when it went out (for
  /// logging transitions; nullopt when not sent or the first). A failed write is reported
  /// once in `problem` (left alone otherwise).
  std::optional<comm::RobotStatusSample> send_status(comm::RobotStatusSample sample,
                                                     core::Nanoseconds now, std::string& problem);
  /// Sends `plan` when it changed and 500 ms have passed since the last one (an unsent change
  /// goes out on a later call); `stamp_ns` is CLOCK_REALTIME.
  void send_plan(const std::string& robot_id, const planning::GlobalPlan& plan,
                 core::Nanoseconds now, std::int64_t stamp_ns, std::string& problem);

  /// The newest status sent (nullopt before the first).
  const std::optional<comm::RobotStatusSample>& published() const noexcept { return published_; }

  /// What is worth a new status sample at once (the rest goes out at 2 Hz).
  static bool status_changed(const comm::RobotStatusSample& a, const comm::RobotStatusSample& b);

 private:
  comm::DaemonPort& port_;
  std::optional<comm::RobotStatusSample> published_;
  core::Nanoseconds last_status_{0};
  bool status_failed_ = false;
  comm::PlanSample plan_;  ///< the last plan published (its buffer reused)
  bool plan_sent_ = false;
  core::Nanoseconds last_plan_{0};
  bool plan_failed_ = false;
};

}  // namespace amr::robot
