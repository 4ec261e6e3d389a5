#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "amr/core/pose.hpp"

namespace amr::traffic {

/// One robot as the server knows it.
struct RobotTrack {
  std::string robot_id;
  core::Pose2 pose;           ///< [m, m, rad] last reported
  core::Twist2 twist;         ///< [m/s, rad/s]
  double radius_m = 0.3;      ///< [m]
  std::int64_t stamp_ns = 0;  ///< [ns] of the last pose
  bool alive = false;         ///< pose writer's liveliness
  bool has_pose = false;
};

/// Collects every robot's `/<robot>/pose` and liveliness for `/multi_robot`. A robot whose
/// liveliness lapses stays in the list marked lost (never silently dropped). Not thread-safe:
/// the server's event thread owns it.
class FleetRelay {
 public:
  /// Poses older than the last one of the same robot (by stamp) are ignored.
  void on_pose(const RobotTrack& pose);
  void on_liveliness(const std::string& robot_id, bool alive);
  /// Robots that reported at least one pose, sorted by id.
  std::vector<RobotTrack> fleet() const;
  const RobotTrack* find(const std::string& robot_id) const;
  /// Every robot heard of, by id (without the copy fleet() makes; some have no pose yet).
  const std::map<std::string, RobotTrack>& tracks() const noexcept { return robots_; }

 private:
  std::map<std::string, RobotTrack> robots_;
};

}  // namespace amr::traffic
