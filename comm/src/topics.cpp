#include "amr/comm/topics.hpp"

namespace amr::comm {

std::string ros_name(Topic topic, std::string_view robot_id) {
  switch (topic) {
    case Topic::map:
      return "/map";
    case Topic::prohibition_mask:
      return "/prohibition_mask";
    case Topic::lane_mask:
      return "/lane_mask";
    case Topic::regions:
      return "/regions";
    case Topic::pose: {
      std::string name;
      name.reserve(robot_id.size() + 6);
      name.append("/").append(robot_id).append("/pose");
      return name;
    }
    case Topic::multi_robot:
      return "/multi_robot";
    case Topic::ticket:
      return "/ticket";
    case Topic::ticket_reply:
      return "/ticket_reply";
    case Topic::region_state:
      return "/region_state";
  }
  return "/unknown";
}

std::string dds_name(Topic topic, std::string_view robot_id) {
  std::string name = "rt";
  name.append(ros_name(topic, robot_id));
  return name;
}

bool valid_robot_id(std::string_view id) noexcept {
  if (id.empty() || (id[0] >= '0' && id[0] <= '9')) {
    return false;
  }
  for (const char c : id) {
    const bool ok =
        (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) {
      return false;
    }
  }
  return true;
}

}  // namespace amr::comm
