#include "amr/traffic/fleet_relay.hpp"

namespace amr::traffic {

void FleetRelay::on_pose(const RobotTrack& pose) {
  RobotTrack& t = robots_[pose.robot_id];
  if (t.has_pose && pose.stamp_ns < t.stamp_ns) {
    return;
  }
  t = pose;
  t.has_pose = true;
  t.alive = true;  // a pose is a sign of life
}

void FleetRelay::on_liveliness(const std::string& robot_id, bool alive) {
  robots_[robot_id].robot_id = robot_id;
  robots_[robot_id].alive = alive;
}

std::vector<RobotTrack> FleetRelay::fleet() const {
  std::vector<RobotTrack> out;
  for (const auto& [id, t] : robots_) {
    if (t.has_pose) {
      out.push_back(t);
    }
  }
  return out;
}

const RobotTrack* FleetRelay::find(const std::string& robot_id) const {
  const auto it = robots_.find(robot_id);
  return it == robots_.end() ? nullptr : &it->second;
}

}  // namespace amr::traffic
