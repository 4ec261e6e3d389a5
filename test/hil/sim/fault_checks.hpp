#pragma once
// What the fleet fault tests (test_hil_faults, test_hil_network_faults) share: the robots'
// overlay and the waits that set up "one robot holds the region, the other waits".
#include <chrono>
#include <string>

#include "world_only_fleet.hpp"

namespace amr::hil {

// As the real-time scenario tests (test_hil_world_only.cpp), but the modules' heartbeat
// consumer at 3 periods of the master's heartbeat: the limit the amrd fault checks.
inline constexpr int kHeartbeatMs = 250;
inline constexpr const char* kFaultOverlay =
    "control: {rate_hz: 50, tpdo_miss_limit: 50, lock_memory: false}\n"
    "can: {heartbeat_producer_ms: 250, heartbeat_consumer_ms: 750}\n"
    "amcl: {min_particles: 100, max_particles: 500}\n";

inline int count(const std::string& text, const std::string& needle) {
  int n = 0;
  for (auto p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) {
    ++n;
  }
  return n;
}

/// Waits until some robot holds `region` and its pose (as the server has it) is inside the
/// polygon; returns its id ("" on timeout).
inline std::string wait_for_holder_inside(WorldOnlyFleet& f, const std::string& region,
                                          std::chrono::seconds timeout) {
  std::string who;
  const core::Region* r = f.region(region);
  if (r == nullptr) {
    return who;
  }
  (void)wait_until(
      [&] {
        const auto h = f.holder(region);
        if (!h || h->empty()) {
          return false;
        }
        const auto s = f.robot_status(*h);
        if (s && r->contains(s->position)) {
          who = *h;
          return true;
        }
        return false;
      },
      timeout);
  return who;
}

inline std::string other_robot(const WorldOnlyFleet& f, const std::string& id) {
  return f.robot_ids().at(0) == id ? f.robot_ids().at(1) : f.robot_ids().at(0);
}

}  // namespace amr::hil
