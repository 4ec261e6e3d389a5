// The DWA's turn to a free heading (DwaPlanner's doc comment): the search and the turn.
#include <algorithm>
#include <cmath>
#include <limits>

#include "amr/core/angles.hpp"
#include "amr/planning/dwa_planner.hpp"

namespace amr::planning {

namespace {

constexpr double kHeadingStepRad = 0.2;
constexpr int kHeadingSteps = 15;     // +-3 rad
constexpr int kTurnSamples = 9;       // angular samples per candidate heading
constexpr double kReachedRad = 0.05;  // the turn is done within this of the target
constexpr int kMaxTurnCycles = 60;    // a half turn at the angular limits, with margin
constexpr int kPreferTranslationCycles = 20;
constexpr double kMovedM = 0.1;  // translation ends a turn: the situation changed

}  // namespace

std::optional<double> DwaPlanner::free_heading(const DwaInput& input, bool align,
                                               const core::Pose2& goal) const {
  const config::DwaConfig& p = params_;
  const double period = 1.0 / p.controller_frequency;
  // From rest, as the robot will be after the turn.
  const VelocityRange v_window = dynamic_window(0.0, period, linear_limits());
  const VelocityRange w_window = dynamic_window(0.0, period, angular_limits());
  DwaInput turned = input;
  turned.velocity = {};
  DwaResult scratch;
  CriticTerms terms;
  double best = std::numeric_limits<double>::infinity();
  std::optional<double> best_yaw;
  for (int k = 1; k <= kHeadingSteps; ++k) {
    for (const double sign : {1.0, -1.0}) {
      turned.pose.yaw = core::normalize_angle(input.pose.yaw + sign * kHeadingStepRad * k);
      for (int i = 1; i < p.vx_samples; ++i) {
        const double v = v_window.lo + (v_window.hi - v_window.lo) * static_cast<double>(i) /
                                           static_cast<double>(std::max(1, p.vx_samples - 1));
        if (std::abs(v) < p.trans_stopped_velocity) {
          continue;
        }
        for (int j = 0; j < kTurnSamples; ++j) {
          const double w = w_window.lo + (w_window.hi - w_window.lo) * static_cast<double>(j) /
                                             static_cast<double>(kTurnSamples - 1);
          double total = 0.0;
          if (score(turned, {v, w}, false, align, goal, scratch, total, terms) && total < best) {
            best = total;
            best_yaw = turned.pose.yaw;
          }
        }
      }
    }
  }
  return best_yaw;
}

bool DwaPlanner::continue_turn(const DwaInput& input, DwaResult& result) {
  if (!turn_to_) {
    return false;
  }
  const double error = core::shortest_angular_distance(input.pose.yaw, *turn_to_);
  if (std::abs(error) < kReachedRad) {
    turn_to_.reset();
    prefer_translation_cycles_ = kPreferTranslationCycles;
    return false;
  }
  if (++turn_cycles_ > kMaxTurnCycles ||
      core::distance(input.pose.position(), turn_origin_) > kMovedM) {
    turn_to_.reset();
    return false;
  }
  // Proportional near the target so the turn ends at rest, within the dynamic window.
  const double w = std::clamp(2.0 * error, result.w_window.lo, result.w_window.hi);
  result.status = DwaStatus::ok;
  result.turning_to_free_heading = true;
  result.cmd = {result.v_window.nearest_zero(), w};
  remember_motion(input.pose, {result.cmd.v, result.cmd.w});
  return true;
}

}  // namespace amr::planning
