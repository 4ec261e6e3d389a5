#include "amr/comm/topics.hpp"

namespace amr::comm {
namespace {

std::string robot_topic(std::string_view robot_id, std::string_view leaf) {
  std::string name;
  name.reserve(robot_id.size() + leaf.size() + 1);
  name.append("/").append(robot_id).append(leaf);
  return name;
}

}  // namespace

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
    case Topic::pose:
      return robot_topic(robot_id, "/pose");
    case Topic::goal:
      return robot_topic(robot_id, "/goal");
    case Topic::status:
      return robot_topic(robot_id, "/status");
    case Topic::scan:
      return robot_topic(robot_id, "/scan");
    case Topic::fleet:
      return robot_topic(robot_id, "/fleet");
    case Topic::own_ticket_reply:
      return robot_topic(robot_id, "/ticket_reply");
    case Topic::plan:
      return robot_topic(robot_id, "/plan");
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

namespace amr::comm {

bool per_robot(Topic topic) noexcept {
  return topic == Topic::pose || topic == Topic::goal || topic == Topic::status ||
         topic == Topic::scan || topic == Topic::fleet || topic == Topic::own_ticket_reply ||
         topic == Topic::plan;
}

}  // namespace amr::comm
