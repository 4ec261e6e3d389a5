// The DWA prices lanes along each rollout's own direction of travel (fleet navigation issue):
// a robot turned against its lane is never walled in where it stands, and it never drives
// against a lane; and a robot pushed too close to a wall can get away from it.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "amr/core/angles.hpp"
#include "amr/core/cost_values.hpp"
#include "amr/core/lane_rule.hpp"
#include "amr/planning/dwa_planner.hpp"
#include "test_costmaps.hpp"

namespace amr::planning {
namespace {

constexpr double kRadius = 0.3;

core::Grid<std::uint16_t> lanes_everywhere(const core::GridGeometry& geo, double lane_rad) {
  const auto pixel = static_cast<std::uint16_t>(std::lround(core::rad_to_deg(lane_rad) * 100.0));
  return core::Grid<std::uint16_t>(geo, pixel);
}

std::vector<core::Pose2> line(core::Vec2 a, core::Vec2 b) {
  std::vector<core::Pose2> path;
  const double yaw = std::atan2(b.y - a.y, b.x - a.x);
  const int n = static_cast<int>(std::ceil(core::distance(a, b) / 0.05));
  for (int i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) / n;
    path.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), yaw});
  }
  return path;
}

/// The master as the paper's lane layer prices it for one yaw: every lane cell from that yaw.
core::Grid<std::uint8_t> master_for_yaw(const core::Grid<std::uint8_t>& base,
                                        const core::Grid<std::uint16_t>& lanes, double yaw) {
  core::Grid<std::uint8_t> out = base;
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i] = std::max(out[i], core::lane_pixel_cost(yaw, lanes[i], core::LaneRule{}));
  }
  return out;
}

TEST(DwaLanes, ARobotFacingAgainstItsLaneIsNotTrapped) {
  // Lane to +x everywhere; the robot faces -x (after a recovery rotation); the path goes +x.
  const auto base = test::free_costmap(120, 80, 0.05);
  const auto lanes = lanes_everywhere(base.geometry(), 0.0);
  const auto path = line({3.0, 2.0}, {5.5, 2.0});
  const core::Pose2 pose{3.0, 2.0, core::kPi};

  // Priced from the current yaw (the master), every cell is lethal: nothing moves.
  DwaPlanner yaw_priced(config::DwaConfig{}, kRadius);
  const auto master = master_for_yaw(base, lanes, pose.yaw);
  const DwaResult trapped = yaw_priced.compute({pose, {}, &master, path});
  EXPECT_EQ(trapped.status, DwaStatus::no_admissible_trajectory);

  // Priced along each rollout: turning towards the lane and driving with it are admissible.
  DwaPlanner planner(config::DwaConfig{}, kRadius);
  DwaInput in{pose, {}, &base, path};
  in.lanes = &lanes;
  const DwaResult r = planner.compute(in);
  ASSERT_EQ(r.status, DwaStatus::ok) << describe(r);
  EXPECT_GT(r.rejected_for(Rejection::against_lane), 0U);
}

TEST(DwaLanes, NeverDrivesAgainstALane) {
  // The only path runs against the lane: forward motion along it is rejected; the planner
  // may turn on the spot but never travels against the lane, not even a little each cycle.
  const auto base = test::free_costmap(120, 80, 0.05);
  const auto lanes = lanes_everywhere(base.geometry(), 0.0);
  const auto path = line({5.0, 2.0}, {2.0, 2.0});
  DwaPlanner planner(config::DwaConfig{}, kRadius);
  core::Pose2 pose{5.0, 2.0, core::kPi};
  core::Twist2 v{};
  for (int k = 0; k < 50; ++k) {
    DwaInput in{pose, v, &base, path};
    in.lanes = &lanes;
    const DwaResult r = planner.compute(in);
    if (r.status != DwaStatus::ok) {
      break;
    }
    v = r.cmd;
    pose.yaw += v.w * 0.1;
    pose.x += v.v * 0.1 * std::cos(pose.yaw);
    pose.y += v.v * 0.1 * std::sin(pose.yaw);
  }
  EXPECT_GE(pose.x, 5.0 - 0.05) << "drove " << 5.0 - pose.x << " m against the lane";
}

TEST(DwaLanes, ReversingIsPricedBackwards) {
  // Lane to -x; the robot faces +x and the path lies behind it: backing up travels with the
  // lane, so reversing is admissible although the heading points against it.
  const auto base = test::free_costmap(120, 80, 0.05);
  const auto lanes = lanes_everywhere(base.geometry(), core::kPi);
  config::DwaConfig p;
  p.min_vel_x = -0.3;
  DwaPlanner planner(p, kRadius);
  const auto path = line({3.0, 2.0}, {1.5, 2.0});
  DwaInput in{{3.0, 2.0, 0.0}, {-0.1, 0.0}, &base, path};
  in.lanes = &lanes;
  const DwaResult r = planner.compute(in);
  ASSERT_EQ(r.status, DwaStatus::ok) << describe(r);
  EXPECT_LT(r.cmd.v, 0.0);
}

TEST(DwaLanes, EscapesFromAnInscribedCellWithoutGettingCloser) {
  // A wall 0.2 m from the centre of a 0.3 m robot (pushed there by a recovery): every
  // trajectory used to be a collision, so it stood there for ever. It may now move within its
  // own footprint as long as it gets no closer, and it drives away to its path.
  auto costs = test::free_costmap(120, 80, 0.05);
  test::add_box(costs, 0.0, 2.45, 6.0, 2.6);
  test::inflate(costs, kRadius, 0.55);
  DwaPlanner planner(config::DwaConfig{}, kRadius);
  core::Pose2 pose{3.0, 2.25, -0.3};
  const auto path = line({3.0, 1.5}, {5.8, 1.5});
  core::Twist2 v{};
  double closest_y = pose.y;
  for (int k = 0; k < 30; ++k) {
    const DwaResult r = planner.compute({pose, v, &costs, path});
    ASSERT_EQ(r.status, DwaStatus::ok) << describe(r) << " at cycle " << k;
    v = r.cmd;
    pose.yaw += v.w * 0.1;
    pose.x += v.v * 0.1 * std::cos(pose.yaw);
    pose.y += v.v * 0.1 * std::sin(pose.yaw);
    closest_y = std::max(closest_y, pose.y);
  }
  EXPECT_LE(closest_y, 2.25 + 0.05) << "moved towards the wall";
  EXPECT_LT(pose.y, 1.9) << "never got out";
}

}  // namespace
}  // namespace amr::planning
