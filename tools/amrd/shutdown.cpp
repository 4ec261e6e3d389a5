#include "shutdown.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include "amr/firmware_if/cia402.hpp"
#include "daemon_log.hpp"

namespace amr::tools {

using namespace std::chrono_literals;

std::vector<std::string> release_regions(robot::RobotNode& node, robot::RobotInbox& inbox,
                                         const core::Clock& clock,
                                         std::chrono::milliseconds timeout) {
  std::vector<std::string> pending;
  for (const auto& [region, state] : node.region_client().grant_states()) {
    if (state != traffic::GrantState::outside && state != traffic::GrantState::unavailable) {
      pending.push_back(region);
      daemon_log("shutdown: releasing %s (%s)", region.c_str(),
                 std::string(traffic::to_string(state)).c_str());
    }
  }
  node.shutdown(clock.now());
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!pending.empty() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(20ms);
    const robot::InboxBatch in = inbox.drain();
    auto confirm = [&](const std::string& region) {
      const auto it = std::find(pending.begin(), pending.end(), region);
      if (it != pending.end()) {
        daemon_log("shutdown: released %s (confirmed by the traffic server)", region.c_str());
        pending.erase(it);
      }
    };
    for (const auto& reply : in.replies) {
      if (reply.robot_id == node.id() && reply.status == traffic::ReplyStatus::released) {
        for (const auto& region : reply.region_ids) {
          confirm(region);
        }
      }
    }
    if (in.region_state) {
      for (const auto& s : *in.region_state) {
        const bool ours = s.holder == node.id() ||
                          std::find(s.queue.begin(), s.queue.end(), node.id()) != s.queue.end();
        if (!ours) {
          confirm(s.region_id);
        }
      }
    }
  }
  for (const auto& region : pending) {
    daemon_log("shutdown: release of %s not confirmed within %lld ms", region.c_str(),
               static_cast<long long>(timeout.count()));
  }
  return pending;
}

bool stop_wheels(robot::RobotNode& node, robot::RobotThreads& threads,
                 firmware_if::WheelModuleDriver& driver, const core::Clock& clock,
                 std::chrono::milliseconds timeout) {
  // The planning thread is gone: this thread is now the command's single writer.
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    node.controller().command({core::Twist2{}, clock.now()});
    const auto v = node.control_outputs().odometry.velocity;
    if (std::abs(v.v) < 0.005 && std::abs(v.w) < 0.01) {
      break;
    }
    if (std::chrono::steady_clock::now() > deadline) {
      daemon_log("shutdown: still moving after %lld ms (v=%.3f m/s, w=%.3f rad/s)",
                 static_cast<long long>(timeout.count()), v.v, v.w);
      break;
    }
    std::this_thread::sleep_for(20ms);
  }
  threads.stop_control();
  driver.set_disabled(true);
  bool off = false;
  for (int i = 0; i < 50 && !off; ++i) {  // about 0.5 s of cycles at 100 Hz
    (void)driver.cycle();
    off = driver.all_disabled();
    std::this_thread::sleep_for(10ms);
  }
  std::string states;
  for (std::size_t i = 0; i < driver.module_count(); ++i) {
    const auto& m = driver.module(i);
    states += (i == 0 ? "" : ", ") + std::string(i == 0 ? "left " : "right ") +
              std::string(firmware_if::cia402::to_string(m.state)) +
              " commanded=" + std::to_string(m.commanded_velocity);
  }
  daemon_log("shutdown: wheels stopped, drives %s (%s)", off ? "disabled" : "NOT disabled",
             states.c_str());
  return off;
}

}  // namespace amr::tools
