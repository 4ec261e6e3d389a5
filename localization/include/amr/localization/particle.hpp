#pragma once

#include "amr/core/pose.hpp"

namespace amr::localization {

/// One hypothesis of the robot's pose in the map frame, with its importance weight.
struct Particle {
  core::Pose2 pose{};   ///< [m, m, rad] robot base in the map frame
  double weight = 0.0;  ///< normalized over the set after every sensor update
};

}  // namespace amr::localization
