#include "amr/sim/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "amr/core/cost_values.hpp"
#include "amr/core/lane_rule.hpp"

namespace amr::sim {
namespace {

core::Grid<std::uint8_t> empty_world() {
  return core::Grid<std::uint8_t>({200, 100, 0.1, {0, 0, 0}}, core::kFreeCost);  // 20 m x 10 m
}

core::Region square_region(const std::string& id, double x0, double y0, double size) {
  const std::vector<core::Vec2> v{
      {x0, y0}, {x0 + size, y0}, {x0 + size, y0 + size}, {x0, y0 + size}};
  return {id, core::ConvexPolygon::from_points(v).value(), 0.5, {}};
}

RobotSample sample(const std::string& id, double x, double y, double yaw, double v) {
  RobotSample s;
  s.id = id;
  s.pose = {x, y, yaw};
  s.speed_m_s = v;
  s.radius_m = 0.3;
  return s;
}

TEST(Metrics, PathLengthReachedAndWaitTime) {
  const auto world = empty_world();
  MetricsRecorder rec({"s", &world, nullptr, nullptr, {}});
  for (int i = 0; i <= 100; ++i) {
    auto s = sample("a", 1.0 + 0.05 * i, 5.0, 0.0, 0.5);
    s.plan_done = i == 100;
    rec.record(i * 0.1, 0.1, {s});
  }
  for (int i = 0; i < 10; ++i) {  // standing still, plan done: not waiting
    auto s = sample("a", 6.0, 5.0, 0.0, 0.0);
    s.plan_done = true;
    rec.record(10.0 + i * 0.1, 0.1, {s});
  }
  const auto m = rec.finish(1.0, false);
  EXPECT_TRUE(m.completed);
  EXPECT_FALSE(m.deadlock);
  EXPECT_NEAR(m.robots.at("a").path_length_m, 5.0, 1e-9);
  EXPECT_TRUE(m.robots.at("a").reached);
  EXPECT_NEAR(m.robots.at("a").time_s, 10.0, 1e-9);
  EXPECT_NEAR(m.robots.at("a").wait_s, 0.0, 1e-9);
}

TEST(Metrics, ProhibitedTimeCountsTheCentreOnMaskCells) {
  const auto world = empty_world();
  auto mask = empty_world();
  for (int y = 40; y < 60; ++y) {
    for (int x = 80; x < 120; ++x) {
      mask.at({x, y}) = core::kLethalCost;  // 8..12 m x 4..6 m
    }
  }
  MetricsRecorder rec({"s", &world, &mask, nullptr, {}});
  for (int i = 0; i < 200; ++i) {  // 0.1 m per 0.1 s along y = 5 from x = 0 to 20
    rec.record(i * 0.1, 0.1, {sample("a", 0.05 + 0.1 * i, 5.0, 0.0, 1.0)});
  }
  EXPECT_NEAR(rec.finish(1.0, true).robots.at("a").prohibited_s, 4.0, 1e-9);
}

TEST(Metrics, LaneViolationOnlyWhileMovingAgainstTheLane) {
  const auto world = empty_world();
  core::Grid<std::uint16_t> lanes({200, 100, 0.1, {0, 0, 0}}, core::kNoLane);
  for (int y = 0; y < 100; ++y) {
    for (int x = 50; x < 150; ++x) {
      lanes.at({x, y}) = 0;  // lane points +x over 5..15 m
    }
  }
  MetricsRecorder rec({"s", &world, nullptr, &lanes, {}});
  double t = 0.0;
  for (int i = 0; i < 10; ++i) {  // against the lane, moving: 1.0 s
    rec.record(t += 0.1, 0.1, {sample("a", 10.0, 5.0, M_PI, 0.5)});
  }
  for (int i = 0; i < 10; ++i) {  // against the lane, standing: not counted
    rec.record(t += 0.1, 0.1, {sample("a", 10.0, 5.0, M_PI, 0.0)});
  }
  for (int i = 0; i < 10; ++i) {  // reversing while facing +x: moving toward -x: counted
    rec.record(t += 0.1, 0.1, {sample("a", 10.0, 5.0, 0.0, -0.3)});
  }
  for (int i = 0; i < 10; ++i) {  // across the lane (cos = 0): not counted
    rec.record(t += 0.1, 0.1, {sample("a", 10.0, 5.0, M_PI / 2, 0.5)});
  }
  for (int i = 0; i < 10; ++i) {  // off the lane: not counted
    rec.record(t += 0.1, 0.1, {sample("a", 2.0, 5.0, M_PI, 0.5)});
  }
  EXPECT_NEAR(rec.finish(1.0, false).robots.at("a").lane_violation_s, 2.0, 1e-9);
}

TEST(Metrics, CollisionsAreContactEventsAndSeparationIsTheSmallestGap) {
  auto world = empty_world();
  world.at({100, 80}) = core::kLethalCost;  // cell 10.0..10.1 x 8.0..8.1
  MetricsRecorder rec({"s", &world, nullptr, nullptr, {}});
  // a approaches b head-on, touches for three steps, separates, touches again.
  const double gaps[] = {1.0, 0.5, 0.1, -0.01, -0.05, -0.01, 0.2, -0.02, 0.3};
  double t = 0.0;
  for (const double gap : gaps) {
    rec.record(t += 0.1, 0.1,
               {sample("a", 5.0, 5.0, 0, 0.1), sample("b", 5.0 + 0.6 + gap, 5.0, M_PI, 0.1)});
  }
  // a touches the world cell once (centre 0.25 m below it), for two steps.
  rec.record(t += 0.1, 0.1, {sample("a", 10.05, 7.75, 0, 0), sample("b", 1, 1, 0, 0)});
  rec.record(t += 0.1, 0.1, {sample("a", 10.05, 7.75, 0, 0), sample("b", 1, 1, 0, 0)});
  rec.record(t += 0.1, 0.1, {sample("a", 10.05, 7.0, 0, 0), sample("b", 1, 1, 0, 0)});
  const auto m = rec.finish(1.0, false);
  EXPECT_EQ(m.collisions, 3);
  EXPECT_NEAR(m.min_separation_m, -0.05, 1e-9);
}

TEST(Metrics, RegionEntriesAndOccupancy) {
  const auto world = empty_world();
  MetricsRecorder rec({"s", &world, nullptr, nullptr, {square_region("narrow", 8, 4, 2)}});
  double t = 0.0;
  rec.record(t += 0.1, 0.1, {sample("amr_a", 5, 5, 0, 0), sample("amr_b", 9, 5, 0, 0.5)});
  rec.record(t += 0.1, 0.1, {sample("amr_a", 5, 5, 0, 0), sample("amr_b", 11, 5, 0, 0.5)});
  rec.record(t += 0.1, 0.1, {sample("amr_a", 9, 5, 0, 0.5), sample("amr_b", 15, 5, 0, 0.5)});
  const auto m = rec.finish(1.0, true);
  EXPECT_EQ(m.regions.at("narrow").entries, (std::vector<std::string>{"amr_b", "amr_a"}));
  EXPECT_EQ(m.regions.at("narrow").max_occupancy, 1);
  EXPECT_TRUE(m.deadlock);  // time limit with unfinished plans
  EXPECT_FALSE(m.completed);
}

TEST(Metrics, LocalizationRmseAndJsonFields) {
  const auto world = empty_world();
  MetricsRecorder rec({"s", &world, nullptr, nullptr, {}});
  auto s1 = sample("a", 5, 5, 0, 0);
  s1.estimate = core::Pose2{5.03, 5.04, 0};  // 5 cm off
  auto s2 = sample("a", 5, 5, 0, 0);
  s2.estimate = core::Pose2{5, 5, 0};
  rec.record(0.1, 0.1, {s1});
  rec.record(0.2, 0.1, {s2});
  const auto m = rec.finish(2.5, false);
  EXPECT_NEAR(m.robots.at("a").loc_rmse_m, std::sqrt(0.05 * 0.05 / 2), 1e-9);
  const std::string json = to_json(m);
  for (const char* key : {"\"scenario\"", "\"completed\"", "\"deadlock\"", "\"sim_time_s\"",
                          "\"wall_time_s\"", "\"collisions\"", "\"min_separation_m\"", "\"robots\"",
                          "\"reached\"", "\"time_s\"", "\"path_length_m\"", "\"prohibited_s\"",
                          "\"lane_violation_s\"", "\"wait_s\"", "\"loc_rmse_m\"", "\"regions\""}) {
    EXPECT_NE(json.find(key), std::string::npos) << key;
  }
}

TEST(Metrics, MinClearanceIsTheSmallestGapToAnOccupiedCellCappedAtTheHorizon) {
  auto world = core::Grid<std::uint8_t>({200, 100, 0.1, {0, 0, 0}}, core::kFreeCost);
  world.at({100, 50}) = core::kLethalCost;  // the square [10.0, 10.1] x [5.0, 5.1]
  MetricsRecorder rec({"s", &world, nullptr, nullptr, {}});
  double t = 0.0;
  const auto at = [&](double x, double y) {
    RobotSample s;
    s.id = "a";
    s.pose = {x, y, 0.0};
    s.radius_m = 0.3;
    return s;
  };
  rec.record(t += 0.1, 0.1, {at(3.0, 5.05)});  // far: capped at the horizon
  EXPECT_NEAR(MetricsRecorder::world_gap_m(world, {3.0, 5.05}, 0.3, kClearanceHorizonM),
              kClearanceHorizonM, 1e-9);
  rec.record(t += 0.1, 0.1, {at(9.5, 5.05)});  // 0.5 m to the face, 0.2 m gap
  EXPECT_NEAR(MetricsRecorder::world_gap_m(world, {9.5, 5.05}, 0.3, kClearanceHorizonM), 0.2, 1e-9);
  rec.record(t += 0.1, 0.1, {at(10.4, 5.45)});  // diagonal: corner (10.1, 5.1) at 0.4610 m
  EXPECT_NEAR(MetricsRecorder::world_gap_m(world, {10.4, 5.45}, 0.3, kClearanceHorizonM),
              std::hypot(0.3, 0.35) - 0.3, 1e-9);
  rec.record(t += 0.1, 0.1, {at(9.0, 5.05)});  // farther again: the minimum stays
  const auto m = rec.finish(1.0, false);
  EXPECT_NEAR(m.robots.at("a").min_clearance_m, std::hypot(0.3, 0.35) - 0.3, 1e-9);
  EXPECT_NE(to_json(m).find("\"min_clearance_m\""), std::string::npos);
  // Touching: zero, never negative.
  EXPECT_EQ(MetricsRecorder::world_gap_m(world, {9.8, 5.05}, 0.3, kClearanceHorizonM), 0.0);
}

TEST(Metrics, LaneViolationFollowsTheDirectionOfMotionNotTheHeading) {
  const auto world = empty_world();
  core::Grid<std::uint16_t> lanes({200, 100, 0.1, {0, 0, 0}}, core::kNoLane);
  lanes.fill(0);  // lane points +x everywhere
  MetricsRecorder rec({"s", &world, nullptr, &lanes, {}});
  double t = 0.0;
  double x = 10.0;
  // Heading across the lane (cos = 0), but the true pose moves -x, against the lane: 1.0 s.
  for (int i = 0; i < 11; ++i) {
    rec.record(t += 0.1, 0.1, {sample("a", x, 5.0, M_PI / 2, 0.5)});
    x -= 0.05;
  }
  // Heading against the lane with a forward speed, but the true pose moves +x, with it: 0 s
  // (by the heading it would be 0.5 s).
  x += 0.05;  // back to the last recorded position
  for (int i = 0; i < 5; ++i) {
    x += 0.05;
    rec.record(t += 0.1, 0.1, {sample("a", x, 5.0, M_PI, 0.5)});
  }
  EXPECT_NEAR(rec.finish(1.0, false).robots.at("a").lane_violation_s, 1.0, 1e-9);
}

TEST(Metrics, RegionViolationsCountSamplesWithTwoRobotsInsideOnePolygon) {
  const auto world = empty_world();
  MetricsRecorder rec({"s",
                       &world,
                       nullptr,
                       nullptr,
                       {square_region("r1", 2.0, 2.0, 2.0), square_region("r2", 10.0, 2.0, 2.0)}});
  double t = 0.0;
  for (int i = 0; i < 5; ++i) {  // one robot in r1, the other in its margin only: none
    rec.record(t += 0.1, 0.1, {sample("a", 3.0, 3.0, 0, 0), sample("b", 4.3, 3.0, 0, 0)});
  }
  for (int i = 0; i < 4; ++i) {  // both in r1: 4 samples
    rec.record(t += 0.1, 0.1, {sample("a", 3.0, 3.0, 0, 0), sample("b", 3.8, 3.0, 0, 0)});
  }
  for (int i = 0; i < 3; ++i) {  // one in each region: none
    rec.record(t += 0.1, 0.1, {sample("a", 3.0, 3.0, 0, 0), sample("b", 11.0, 3.0, 0, 0)});
  }
  const auto m = rec.finish(1.0, false);
  EXPECT_EQ(m.region_violations, 4);
  EXPECT_NE(to_json(m).find("\"region_violations\": 4"), std::string::npos);
}

TEST(Metrics, StuckEpisodesAreStretchesWithoutHalfAMetreOfProgressInTenSeconds) {
  const auto world = empty_world();
  MetricsRecorder rec({"s", &world, nullptr, nullptr, {}});
  double t = 0.0;
  double x = 2.0;
  const auto step = [&](double dx, bool dwelling, const std::string& activity) {
    x += dx;
    auto s = sample("a", x, 5.0, 0.0, dx / 0.1);
    s.dwelling = dwelling;
    s.activity = activity;
    rec.record(t += 0.1, 0.1, {s});
  };
  for (int i = 0; i < 150; ++i) {  // 15 s creeping 0.003 m per 0.1 s: 0.45 m, stuck from 10 s
    step(0.003, false, "driving");
  }
  for (int i = 0; i < 20; ++i) {  // moves on: 1 m in 2 s ends the episode
    step(0.05, false, "driving");
  }
  for (int i = 0; i < 300; ++i) {  // 30 s dwelling in place: not stuck
    step(0.0, true, "dwelling");
  }
  for (int i = 0; i < 150; ++i) {  // 15 s at 0.06 m/s: 0.9 m in 15 s, but 0.5 m per 8.3 s
    step(0.006, false, "driving");
  }
  for (int i = 0; i < 120; ++i) {  // 12 s waiting: a second episode, still going at the end
    step(0.0, false, "waiting_for_region r1");
  }
  const auto m = rec.finish(1.0, true);
  ASSERT_EQ(m.stuck.size(), 2U);
  EXPECT_EQ(m.robots.at("a").stuck_episodes, 2);
  EXPECT_NEAR(m.stuck[0].start_s, 0.1, 1e-9);
  EXPECT_NEAR(m.stuck[0].duration_s, 15.1, 0.05);  // until it left the 0.5 m radius
  EXPECT_TRUE(m.stuck[0].recovered);
  EXPECT_EQ(m.stuck[0].activity, "driving");
  EXPECT_FALSE(m.stuck[1].recovered);
  EXPECT_EQ(m.stuck[1].activity, "waiting_for_region r1");
  // From the last progress (0.5 m reached 6.5 s before the wait began) to the end.
  EXPECT_NEAR(m.stuck[1].duration_s, 18.5, 0.15);
  EXPECT_TRUE(m.deadlock);
}

TEST(Metrics, AFinishedMissionWithAbandonedGoalsIsNeitherWaitingNorStuck) {
  const auto world = empty_world();
  MetricsRecorder rec({"s", &world, nullptr, nullptr, {}});
  for (int i = 0; i < 200; ++i) {
    auto s = sample("a", 3.0, 3.0, 0.0, 0.0);
    s.mission_over = true;
    s.abandoned = 2;
    rec.record(i * 0.1, 0.1, {s});
  }
  const auto m = rec.finish(1.0, false);
  EXPECT_FALSE(m.completed);
  EXPECT_EQ(m.robots.at("a").abandoned, 2U);
  EXPECT_EQ(m.robots.at("a").stuck_episodes, 0);
  EXPECT_EQ(m.robots.at("a").wait_s, 0.0);
}

TEST(Metrics, WaitPlacesNameTheRegionWaitedForOrTheMetreCell) {
  const auto world = empty_world();
  MetricsRecorder rec({"s", &world, nullptr, nullptr, {}});
  for (int i = 0; i < 50; ++i) {
    auto a = sample("a", 3.2, 3.7, 0.0, 0.0);
    a.waiting_for_region = "door";
    auto b = sample("b", 7.4, 1.2, 0.0, 0.0);
    rec.record(i * 0.1, 0.1, {a, b});
  }
  for (int i = 0; i < 30; ++i) {
    auto a = sample("a", 3.2, 3.7, 0.0, 0.0);
    a.plan_done = true;
    auto b = sample("b", 7.4, 1.2, 0.0, 0.0);
    b.waiting_for_region = "door";
    rec.record(5.0 + i * 0.1, 0.1, {a, b});
  }
  const auto m = rec.finish(1.0, false);
  ASSERT_EQ(m.waits.size(), 2U);
  EXPECT_EQ(m.waits[0].place, "region door");
  EXPECT_NEAR(m.waits[0].wait_s, 8.0, 1e-6);
  EXPECT_EQ(m.waits[0].robots, (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(m.waits[1].place, "7.5,1.5");
  EXPECT_NEAR(m.waits[1].wait_s, 5.0, 1e-6);
}

}  // namespace
}  // namespace amr::sim
