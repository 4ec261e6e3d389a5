#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "amr/core/clock.hpp"
#include "amr/core/pose.hpp"

namespace amr::costmap {

/// A robot id short enough to travel through a SeqLock (trivially copyable).
struct RobotId {
  static constexpr std::size_t kMaxLength = 31;
  std::array<char, kMaxLength + 1> text{};

  static RobotId from(std::string_view id) noexcept {
    RobotId r;
    const std::size_t n = std::min(id.size(), kMaxLength);
    for (std::size_t i = 0; i < n; ++i) {
      r.text[i] = id[i];
    }
    return r;
  }
  std::string_view view() const noexcept { return {text.data()}; }
  bool empty() const noexcept { return text[0] == '\0'; }
  friend bool operator==(const RobotId& a, const RobotId& b) noexcept {
    return a.view() == b.view();
  }
};

/// A robot's pose as the fleet layer and the robot itself publish it.
struct RobotPose {
  RobotId id;
  core::Pose2 pose{};          ///< [m, m, rad] in the map frame
  double radius_m = 0.3;       ///< circular footprint [m]
  core::Nanoseconds stamp{0};  ///< when the pose was measured (costmap clock)
};

/// One lidar scan in the map frame.
struct LaserScan {
  core::Pose2 sensor_pose{};      ///< [m, m, rad] sensor pose in the map frame
  std::vector<float> ranges_m;    ///< [m]; NaN / inf / <= 0 mean no return
  std::vector<float> angles_rad;  ///< [rad] beam angles in the sensor frame, same length
  float range_max_m = 30.0F;  ///< [m] the sensor's own limit: a return at or beyond it is no hit
  core::Nanoseconds stamp{0};
};

/// Region grant state from the traffic server (`/region_state`, `/ticket_reply`).
struct GrantState {
  std::vector<std::string> held_by_me;      ///< region ids this robot holds
  std::vector<std::string> held_by_others;  ///< region ids another robot holds
  core::Nanoseconds stamp{0};
};

}  // namespace amr::costmap
