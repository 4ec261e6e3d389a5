#include "amr/robot/mission.hpp"

namespace amr::robot {

std::string_view to_string(NodeState state) noexcept {
  switch (state) {
    case NodeState::idle:
      return "idle";
    case NodeState::planning:
      return "planning";
    case NodeState::driving:
      return "driving";
    case NodeState::waiting_for_region:
      return "waiting_for_region";
    case NodeState::dwelling:
      return "dwelling";
    case NodeState::recovering:
      return "recovering";
    case NodeState::waiting_for_robot:
      return "waiting_for_robot";
    case NodeState::waiting_for_route:
      return "waiting_for_route";
    case NodeState::failed:
      return "failed";
    case NodeState::stopped:
      return "stopped";
  }
  return "?";
}

}  // namespace amr::robot
