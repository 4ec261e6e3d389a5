#pragma once

#include "amr/core/pose.hpp"

namespace amr::sim {

/// The simulated robot body: a disc whose true pose follows the wheel speeds that the
/// emulated wheel modules actually produce (their motor model, acceleration limits and
/// faults included), so the control loop and CAN driver under test see real consequences.
struct DiscBody {
  core::Pose2 pose{};
  core::Twist2 velocity{};
  double radius_m = 0.3;

  /// Integrates the exact arc for wheel surface speeds [m/s] held over dt_s.
  void advance(double left_m_s, double right_m_s, double track_width_m, double dt_s) noexcept;
};

}  // namespace amr::sim
