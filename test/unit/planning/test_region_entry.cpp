#include "amr/planning/region_entry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "amr/core/angles.hpp"
#include "amr/planning/dwa_planner.hpp"
#include "amr/planning/global_planner.hpp"
#include "test_costmaps.hpp"

namespace amr::planning {
namespace {

core::Region make_region(double x0, double y0, double x1, double y1, double margin) {
  const std::vector<core::Vec2> pts{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  return core::Region{"narrow", core::ConvexPolygon::from_points(pts).value(), margin, {}};
}

struct RunResult {
  bool reached = false;
  int request_cycle = -1;
  int waited_cycles = 0;
  bool entered_unheld = false;
  core::Pose2 pose_at_grant{};
};

/// Global plan, region-entry guard, DWA and a unicycle in one loop; the ticket is granted
/// `grant_delay` cycles after it was asked for.
RunResult run(const core::Region& region, int grant_delay) {
  const auto costs = test::free_costmap(200, 40, 0.05);  // 10 m x 2 m corridor
  const std::vector<RegionView> views{{&region, false}};
  GlobalPlanner global;
  GlobalPlan plan;
  const PlanRequest request{{0.5, 1.0, 0.0}, {9.5, 1.0, 0.0}, &costs, nullptr, views};
  EXPECT_EQ(global.plan(request, plan), PlanStatus::ok);
  RunResult out;
  int cycle = 0;
  bool held = false;
  std::vector<std::string> asked;
  RegionEntryGuard guard(1.0, 0.15, [&](const std::string& id) {
    asked.push_back(id);
    out.request_cycle = cycle;
  });
  guard.set_plan(plan, views);
  const auto holding = [&](std::size_t) { return held; };
  DwaPlanner dwa(config::DwaConfig{}, 0.3);
  core::Pose2 pose = request.start;
  core::Twist2 velocity{};
  for (; cycle < 1500; ++cycle) {
    if (out.request_cycle >= 0 && cycle == out.request_cycle + grant_delay) {
      held = true;
      out.pose_at_grant = pose;
    }
    const RegionEntryDecision d = guard.update(pose, holding);
    EXPECT_FALSE(d.violation);
    if (d.state == RegionEntryState::waiting) {
      ++out.waited_cycles;
    }
    std::vector<core::Pose2> local(plan.poses.begin(),
                                   plan.poses.begin() + static_cast<long>(d.path_end) + 1);
    if (!(local.back() == d.target)) {
      local.push_back(d.target);
    }
    const DwaResult r = dwa.compute({pose, velocity, &costs, local});
    if (r.status == DwaStatus::goal_reached && d.state == RegionEntryState::clear) {
      out.reached = true;
      break;
    }
    velocity = r.cmd;
    const double dt = 0.1;
    pose = {pose.x + velocity.v * dt * std::cos(pose.yaw),
            pose.y + velocity.v * dt * std::sin(pose.yaw),
            core::normalize_angle(pose.yaw + velocity.w * dt)};
    if (!held && region.in_inflation_region(pose.position())) {
      out.entered_unheld = true;
    }
  }
  EXPECT_EQ(asked.size(), 1U);
  return out;
}

TEST(RegionEntry, StopsBeforeTheRegionWaitsForTheTicketAndThenPasses) {
  const core::Region region = make_region(4.0, 0.0, 6.0, 2.0, 0.5);
  const RunResult r = run(region, 60);
  EXPECT_TRUE(r.reached);
  EXPECT_FALSE(r.entered_unheld);
  ASSERT_GE(r.request_cycle, 0);
  EXPECT_GE(r.waited_cycles, 60);
  // Waiting at the stop target: outside the inflation region, close to its boundary.
  EXPECT_FALSE(region.in_inflation_region(r.pose_at_grant.position()));
  EXPECT_LT(region.hull.signed_distance(r.pose_at_grant.position()), 0.5 + 0.3 + 0.5);
}

TEST(RegionEntry, WaitsAtAConfiguredWaitPoint) {
  core::Region region = make_region(4.0, 0.0, 6.0, 2.0, 0.3);
  region.wait_points = {{3.0, 0.6}};
  const RunResult r = run(region, 40);
  EXPECT_TRUE(r.reached);
  EXPECT_FALSE(r.entered_unheld);
  EXPECT_LT(core::distance(r.pose_at_grant.position(), {3.0, 0.6}), 0.3);
}

TEST(RegionEntryGuard, NeverTargetsAnUnheldRegionAndFlagsAViolation) {
  const auto costs = test::free_costmap(200, 40, 0.05);
  const core::Region region = make_region(4.0, 0.0, 6.0, 2.0, 0.5);
  const std::vector<RegionView> views{{&region, false}};
  GlobalPlanner global;
  GlobalPlan plan;
  ASSERT_EQ(global.plan({{0.5, 1.0, 0.0}, {9.5, 1.0, 0.0}, &costs, nullptr, views}, plan),
            PlanStatus::ok);
  int requests = 0;
  RegionEntryGuard guard(1.0, 0.15, [&](const std::string&) { ++requests; });
  guard.set_plan(plan, views);
  bool held = false;
  const auto holding = [&](std::size_t) { return held; };
  RegionEntryDecision d = guard.update({0.5, 1.0, 0.0}, holding);
  EXPECT_EQ(d.state, RegionEntryState::approaching);
  EXPECT_EQ(d.region_id, "narrow");
  EXPECT_FALSE(region.in_inflation_region(d.target.position()));
  EXPECT_LE(d.path_end, plan.region_stops[0].stop_index);
  EXPECT_EQ(requests, 0);
  d = guard.update(d.target, holding);
  EXPECT_EQ(d.state, RegionEntryState::waiting);
  d = guard.update(d.target, holding);
  EXPECT_EQ(requests, 1);  // asked once only
  d = guard.update({5.0, 1.0, 0.0}, holding);
  EXPECT_TRUE(d.violation);
  held = true;
  d = guard.update({5.0, 1.0, 0.0}, holding);
  EXPECT_FALSE(d.violation);
  EXPECT_EQ(d.state, RegionEntryState::clear);
  EXPECT_EQ(d.path_end, plan.poses.size() - 1);
  EXPECT_EQ(d.target, plan.poses.back());
}

}  // namespace
}  // namespace amr::planning
