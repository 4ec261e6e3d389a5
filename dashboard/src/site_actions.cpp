#include "amr/dashboard/site_actions.hpp"

#include <chrono>
#include <thread>

#include "amr/traffic/control_channel.hpp"

namespace amr::dashboard {
namespace {

using namespace std::chrono_literals;

core::Error failed(const std::string& what) {
  return core::make_error(core::ErrorCode::io_error, what);
}

std::uint64_t new_goal_seq() {
  // As `amr ctl goto`: wall microseconds, increasing across senders' runs.
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::microseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

}  // namespace

core::Result<std::string> SiteActions::release(const std::string& region,
                                               const std::string& lost_holder) {
  auto reply = traffic::control_request(
      control_socket_, "release-lost " + region + " " + lost_holder, std::chrono::seconds(3));
  if (!reply) {
    return failed("traffic server control socket " + control_socket_.string() + ": " +
                  reply.error().message);
  }
  std::string text = *reply;
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) {
    text.pop_back();
  }
  if (text.rfind("ok", 0) != 0) {
    return failed("traffic server: " + text);
  }
  return text;
}

core::Result<std::string> SiteActions::send_goal(const std::string& robot,
                                                 const core::Pose2& goal) {
  const auto give_up = std::chrono::steady_clock::now() + 3s;
  while (port_.goal_readers(robot) == 0) {
    if (std::chrono::steady_clock::now() > give_up) {
      return failed(robot + " reads no goals (/" + robot +
                    "/goal has no reader: is amrd running?)");
    }
    std::this_thread::sleep_for(20ms);
  }
  comm::GoalSample g;
  g.robot_id = robot;
  g.seq = new_goal_seq();
  g.stamp_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                   std::chrono::system_clock::now().time_since_epoch())
                   .count();
  g.goal = goal;
  if (auto ok = port_.send_goal(g); !ok) {
    return ok.error();
  }
  // The robot answers in its status (goal_seq, goal_result): wait for it so the operator
  // hears "rejected: on an occupied map cell" rather than a bare "sent".
  const auto answer_by = std::chrono::steady_clock::now() + 3s;
  while (std::chrono::steady_clock::now() < answer_by) {
    if (const auto r = view_.robot(robot); r && r->status && r->status->goal_seq == g.seq) {
      if (r->status->goal_result == "accepted") {
        return "goal " + std::to_string(g.seq) + " accepted by " + robot;
      }
      return failed("goal " + std::to_string(g.seq) + " rejected by " + robot + ": " +
                    r->status->goal_reason);
    }
    std::this_thread::sleep_for(20ms);
  }
  return "goal " + std::to_string(g.seq) + " sent to " + robot + " (no answer in its status yet)";
}

}  // namespace amr::dashboard
