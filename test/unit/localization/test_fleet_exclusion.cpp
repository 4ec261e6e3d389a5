// Beams through another robot's disc are dropped before weighting; the rest stay, in order.

#include "amr/localization/fleet_exclusion.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "amr/core/angles.hpp"

namespace amr::localization {
namespace {

/// A scan of `n` beams over the full circle, each `range` long, sensor at the base origin.
LaserScan ring_scan(std::size_t n, double range) {
  LaserScan s;
  s.angle_min = -core::kPi;
  s.angle_increment = core::kTwoPi / static_cast<double>(n);
  s.range_min = 0.1;
  s.range_max = 10.0;
  s.ranges.assign(n, range);
  return s;
}

TEST(SegmentWithin, EndPointsAndTheRayBetweenThem) {
  EXPECT_TRUE(segment_within({0, 0}, {2, 0}, {1, 0.2}, 0.3));    // the ray crosses the disc
  EXPECT_TRUE(segment_within({0, 0}, {2, 0}, {2.2, 0}, 0.3));    // the end point is inside
  EXPECT_FALSE(segment_within({0, 0}, {2, 0}, {2.4, 0}, 0.3));   // beyond the end
  EXPECT_FALSE(segment_within({0, 0}, {2, 0}, {1, 0.5}, 0.3));   // beside the ray
  EXPECT_FALSE(segment_within({0, 0}, {2, 0}, {-0.4, 0}, 0.3));  // behind the sensor
  EXPECT_TRUE(segment_within({1, 1}, {1, 1}, {1.1, 1}, 0.3));    // a zero-length segment
}

TEST(FleetExclusion, DropsTheBeamsThatEndOnOrPassThroughAnotherRobot) {
  const LaserScan scan = ring_scan(360, 3.0);
  BeamSelection beams(360);
  ASSERT_EQ(beams.select(scan, {scan.range_min, scan.range_max}, false), 360U);
  // A robot 1.5 m ahead of a robot at (5, 5) facing +y: its disc of 0.3 m (+0.1 margin)
  // covers the bearings within asin(0.4 / 1.5) = 15.5 degrees of straight ahead.
  const core::Pose2 me{5.0, 5.0, core::kPi / 2.0};
  const std::vector<RobotDisc> others{{{5.0, 6.5}, 0.3}};
  const std::size_t dropped = exclude_fleet_beams(beams, me, {}, others, 0.1);
  EXPECT_GE(dropped, 30U);
  EXPECT_LE(dropped, 32U);
  EXPECT_EQ(beams.beams().size(), 360U - dropped);
  for (const Beam& b : beams.beams()) {
    EXPECT_GT(std::abs(b.bearing_rad), core::deg_to_rad(15.0)) << b.bearing_rad;
  }
  // Order is kept (the beam model pairs beams with bearings).
  for (std::size_t i = 1; i < beams.beams().size(); ++i) {
    EXPECT_LT(beams.beams()[i - 1].bearing_rad, beams.beams()[i].bearing_rad);
  }
}

TEST(FleetExclusion, KeepsBeamsThatStopShortOfTheDiscAndIgnoresADiscHoldingUs) {
  const LaserScan scan = ring_scan(90, 0.8);  // every beam stops 0.8 m out
  BeamSelection beams(90);
  ASSERT_EQ(beams.select(scan, {scan.range_min, scan.range_max}, false), 90U);
  const core::Pose2 me{0.0, 0.0, 0.0};
  // One robot 2 m away (the beams end before it), one "robot" centred on us (our own entry).
  const std::vector<RobotDisc> others{{{2.0, 0.0}, 0.3}, {{0.05, 0.0}, 0.35}};
  EXPECT_EQ(exclude_fleet_beams(beams, me, {}, others, 0.1), 0U);
  EXPECT_EQ(beams.beams().size(), 90U);
  EXPECT_EQ(exclude_fleet_beams(beams, me, {}, {}, 0.1), 0U);
}

TEST(FleetExclusion, UsesTheSensorMountForTheRay) {
  // Sensor 0.5 m ahead of the base: a disc between base and sensor is behind the rays that
  // point forward, and in front of the rays that point back.
  LaserScan scan = ring_scan(4, 2.0);  // bearings -180, -90, 0, 90 degrees
  scan.sensor_pose = {0.5, 0.0, 0.0};
  BeamSelection beams(4);
  ASSERT_EQ(beams.select(scan, {scan.range_min, scan.range_max}, false), 4U);
  const std::vector<RobotDisc> others{{{-1.0, 0.0}, 0.2}};
  EXPECT_EQ(exclude_fleet_beams(beams, {0, 0, 0}, scan.sensor_pose, others, 0.0), 1U);
  for (const Beam& b : beams.beams()) {
    EXPECT_GT(b.bearing_rad, -core::kPi + 0.1);  // the backward beam went
  }
}

}  // namespace
}  // namespace amr::localization
