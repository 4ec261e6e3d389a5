#include <algorithm>
#include <cmath>
#include <utility>
#include "amr/core/angles.hpp"
#include "amr/robot/robot_node.hpp"

// World inputs that reach the layers: fleet poses (also kept for AMCL and for the planning
// thread), keep-out and lane masks. Called by the planning thread (inbox drain) or by a
// listener thread (ListenerFeed); each input port has one writer at a time.
namespace amr::robot {

void RobotNode::feed_fleet(const std::vector<comm::FleetEntry>& sample, core::Nanoseconds now) {
  known_fleet_.merge(sample, now);
  const std::vector<comm::FleetEntry>& fleet = known_fleet_.entries();
  // For AMCL: the nearest kMaxFleetDiscs live robots (beams further away than the nearest 32
  // robots are blocked by those anyway).
  FleetDiscs discs;
  const core::Vec2 me = pose().position();
  const auto far = [&](const FleetDisc& d) { return core::distance(d.pose.position(), me); };
  for (const auto& entry : fleet) {
    if (entry.pose.robot_id == options_.robot_id || !entry.alive) {
      continue;
    }
    const FleetDisc d{entry.pose.pose, entry.pose.twist.v, entry.pose.radius_m,
                      entry.pose.stamp_ns};
    if (!core::is_finite(d.pose) || !std::isfinite(d.v_mps) || !std::isfinite(d.radius_m)) {
      continue;
    }
    if (discs.count < kMaxFleetDiscs) {
      discs.robots[discs.count++] = d;
      continue;
    }
    auto* farthest =
        std::max_element(discs.robots.begin(), discs.robots.end(),
                         [&](const FleetDisc& a, const FleetDisc& b) { return far(a) < far(b); });
    if (far(d) < far(*farthest)) {
      *farthest = d;
    }
  }
  fleet_discs_.write(discs);
  // For planning ("who blocks me", the planner's occupants): the nearest FleetView::kMax
  // live robots. The list comes sorted by id, so the first kMax of a big site's fleet could
  // leave out the robot in front of this one.
  FleetView view;
  const auto view_far = [&](const FleetView::Entry& e) {
    return core::distance(e.pose.position(), me);
  };
  for (const auto& entry : fleet) {
    if (entry.pose.robot_id == options_.robot_id || !entry.alive) {
      continue;  // a lost robot's last pose fades out in the fleet layer
    }
    FleetView::Entry* e = nullptr;
    if (view.count < FleetView::kMax) {
      e = &view.robots[view.count++];
    } else {
      auto* farthest = std::max_element(view.robots.begin(), view.robots.end(),
                                        [&](const FleetView::Entry& a, const FleetView::Entry& b) {
                                          return view_far(a) < view_far(b);
                                        });
      if (core::distance(entry.pose.pose.position(), me) < view_far(*farthest)) {
        e = &*farthest;
      }
    }
    if (e != nullptr) {
      *e = FleetView::Entry{};
      const std::size_t n = std::min(entry.pose.robot_id.size(), e->id.size() - 1);
      std::copy_n(entry.pose.robot_id.data(), n, e->id.data());
      e->pose = entry.pose.pose;
      e->radius_m = entry.pose.radius_m;
      e->speed_m_s = std::abs(entry.pose.twist.v);
    }
  }
  fleet_view_.write(view);
  // The fleet layers take what this sample brought that is newer than what they have (they
  // keep every robot, by id, and fade out the ones not heard of again): a heartbeat on
  // /multi_robot may arrive after a newer delta on /<robot>/fleet.
  for (const auto& entry : sample) {
    const comm::FleetEntry* known = known_fleet_.find(entry.pose.robot_id);
    if (entry.pose.robot_id == options_.robot_id || !entry.alive || known == nullptr ||
        known->pose.stamp_ns != entry.pose.stamp_ns) {
      continue;
    }
    costmap::RobotPose p;
    p.id = costmap::RobotId::from(entry.pose.robot_id);
    p.pose = entry.pose.pose;
    p.radius_m = entry.pose.radius_m;
    p.stamp = now;  // receive time on our clock: senders' clocks are not ours
    for (auto* built : {&global_, &local_}) {
      if (built->layers.fleet != nullptr) {
        (void)built->layers.fleet->set_robot_pose(p);
      }
    }
  }
}

std::string RobotNode::feed_prohibition(const core::Grid<std::uint8_t>& mask,
                                        core::Nanoseconds now) {
  std::string problem;
  for (auto* built : {&global_, &local_, &static_}) {
    if (built->layers.prohibition != nullptr) {
      if (auto s = built->layers.prohibition->set_mask(mask, now); !s) {
        problem = "prohibition mask rejected: " + s.error().message;
      }
    }
  }
  return problem;
}

std::string RobotNode::feed_lanes(const core::Grid<std::uint16_t>& lanes, core::Nanoseconds now) {
  if (local_.layers.lane != nullptr) {
    if (auto s = local_.layers.lane->set_lanes(lanes, now); !s) {
      return "lane mask rejected: " + s.error().message;
    }
  }
  return {};
}

}  // namespace amr::robot
