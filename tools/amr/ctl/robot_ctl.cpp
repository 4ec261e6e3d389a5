#include "robot_ctl.hpp"

#include <condition_variable>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

namespace amr::tools {
namespace {

using namespace std::chrono_literals;

/// Statuses received on listener threads, read by the command's thread.
class StatusBoard {
 public:
  void put(const comm::RobotStatusSample& s) {
    {
      const std::lock_guard lock(mutex_);
      latest_[s.robot_id] = s;
    }
    changed_.notify_all();
  }
  /// Waits until `done(latest)` holds or the timeout passes.
  template <class Pred>
  bool wait(std::chrono::milliseconds timeout, Pred done) {
    std::unique_lock lock(mutex_);
    return changed_.wait_for(lock, timeout, [&] { return done(latest_); });
  }
  std::optional<comm::RobotStatusSample> get(const std::string& robot) {
    const std::lock_guard lock(mutex_);
    const auto it = latest_.find(robot);
    return it == latest_.end() ? std::nullopt : std::optional(it->second);
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<std::string, comm::RobotStatusSample> latest_;
};

std::string where(const config::CommConfig& comm) {
  return "domain " + std::to_string(comm.domain_id) + ", transport " + comm.transport;
}

std::uint64_t new_goal_seq() {
  // Increasing across invocations (and unique enough across operators): wall microseconds.
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000U +
         static_cast<std::uint64_t>(ts.tv_nsec / 1000);
}

/// The operator port with a status subscription per robot feeding `board`; nullptr after
/// printing why it failed.
std::unique_ptr<comm::OperatorPort> open_port(const config::CommConfig& comm,
                                              const std::vector<std::string>& robots,
                                              StatusBoard& board) {
  auto port = comm::make_dds_operator_port(comm, "amr_ctl");
  if (!port) {
    std::cout << "error DDS: " << port.error().message << "\n";
    return nullptr;
  }
  for (const auto& r : robots) {
    if (auto s = (*port)->watch_status(
            r, [&board](const comm::RobotStatusSample& st) { board.put(st); });
        !s) {
      std::cout << "error " << s.error().message << "\n";
      return nullptr;
    }
  }
  return std::move(*port);
}

}  // namespace

std::string format_status(const comm::RobotStatusSample& s) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "%s  state=%s  x=%.2f y=%.2f yaw=%.2f  v=%.2f w=%.2f  step=%u/%u%s  waiting_for=%s"
                "  safety=%s  faults=%s",
                s.robot_id.c_str(), s.state.c_str(), s.pose.x, s.pose.y, s.pose.yaw, s.velocity.v,
                s.velocity.w, s.steps == 0 ? 0U : std::min(s.step + 1, s.steps), s.steps,
                s.mission_done && s.steps > 0 ? (s.failed_steps > 0 ? " (failed)" : " (done)") : "",
                s.waiting_for.empty() ? "-" : s.waiting_for.c_str(), s.safety.c_str(),
                s.faults.empty() ? "-" : s.faults.c_str());
  std::string out = buf;
  std::snprintf(buf, sizeof buf, "  loc=%s std_xy=%.3f std_yaw=%.3f explained=%.2f fleet_beams=%u",
                s.loc_uncertain ? "uncertain" : "ok", s.loc_std_xy_m, s.loc_std_yaw_rad,
                s.loc_explained, s.loc_beams_excluded_fleet);
  out += buf;
  if (s.goal_seq != 0) {
    out += "  goal=" + std::to_string(s.goal_seq) + " " + s.goal_result;
    if (!s.goal_reason.empty()) {
      out += " (" + s.goal_reason + ")";
    }
  }
  if (!s.last_problem.empty()) {
    out += "  problem=\"" + s.last_problem + "\"";
  }
  return out;
}

int ctl_goto(const config::CommConfig& comm, const std::string& robot, const core::Pose2& goal,
             std::chrono::milliseconds timeout) {
  StatusBoard board;
  auto port = open_port(comm, {robot}, board);
  if (!port) {
    return 1;
  }
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (port->goal_readers(robot) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      std::cout << "error no amrd for " << robot << " (no reader of /" << robot << "/goal on "
                << where(comm) << " within " << timeout.count() << " ms)\n";
      return 1;
    }
    std::this_thread::sleep_for(20ms);
  }
  comm::GoalSample g;
  g.robot_id = robot;
  g.seq = new_goal_seq();
  g.goal = goal;
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  g.stamp_ns = static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
  if (auto s = port->send_goal(g); !s) {
    std::cout << "error " << s.error().message << "\n";
    return 1;
  }
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(std::max(
      deadline - std::chrono::steady_clock::now(), std::chrono::steady_clock::duration(1s)));
  const bool answered = board.wait(left, [&](const auto& latest) {
    const auto it = latest.find(robot);
    return it != latest.end() && it->second.goal_seq == g.seq;
  });
  if (!answered) {
    std::cout << "error goal " << g.seq << " sent to " << robot << ", no answer in its /" << robot
              << "/status within " << left.count() << " ms\n";
    return 1;
  }
  const auto st = *board.get(robot);
  if (st.goal_result != "accepted") {
    std::cout << "error goal " << g.seq << " rejected by " << robot << ": " << st.goal_reason
              << "\n";
    return 1;
  }
  char buf[160];
  std::snprintf(buf, sizeof buf, "ok goal %llu accepted by %s: (%.3f, %.3f, %.3f)\n",
                static_cast<unsigned long long>(g.seq), robot.c_str(), goal.x, goal.y, goal.yaw);
  std::cout << buf;
  return 0;
}

int ctl_robots(const config::CommConfig& comm, const std::vector<std::string>& robots,
               std::chrono::milliseconds timeout) {
  StatusBoard board;
  const auto port = open_port(comm, robots, board);
  if (!port) {
    return 1;
  }
  // /<robot>/status is transient-local: a running robot's newest status arrives on discovery.
  (void)board.wait(timeout, [&](const auto& latest) {
    for (const auto& r : robots) {
      if (!latest.contains(r)) {
        return false;
      }
    }
    return true;
  });
  bool all = true;
  std::string out = "ok robots\n";
  for (const auto& r : robots) {
    if (const auto st = board.get(r)) {
      out += format_status(*st) + "\n";
    } else {
      all = false;
      out += r + "  no status within " + std::to_string(timeout.count()) +
             " ms (amrd not running on " + where(comm) + "?)\n";
    }
  }
  if (!all) {
    out.replace(0, 2, "error");
  }
  std::cout << out;
  return all ? 0 : 1;
}

}  // namespace amr::tools
