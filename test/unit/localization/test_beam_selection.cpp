#include "amr/localization/beam_selection.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "amr/core/angles.hpp"

namespace amr::localization {
namespace {

LaserScan scan_of(std::size_t n, double range) {
  LaserScan s;
  s.ranges.assign(n, range);
  s.angle_min = -core::kPi;
  s.angle_increment = core::kTwoPi / static_cast<double>(n);
  s.range_min = 0.1;
  s.range_max = 10.0;
  return s;
}

TEST(BeamSelection, TakesEvenlySpacedBeamsIncludingBothEnds) {
  BeamSelection sel(5);
  const LaserScan s = scan_of(9, 2.0);
  ASSERT_EQ(sel.select(s, {0.1, 10.0}, false), 5U);
  const auto beams = sel.beams();
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_NEAR(beams[k].bearing_rad, s.bearing(2 * k), 1e-12);  // 0, 2, 4, 6, 8
  }
  BeamSelection all(60);
  EXPECT_EQ(all.select(s, {0.1, 10.0}, false), 9U);  // fewer beams than max_beams
}

TEST(BeamSelection, DropsNanShortAndMaxRangeBeamsAndFlagsMaxRangeForTheBeamModel) {
  LaserScan s = scan_of(6, 2.0);
  s.ranges[0] = std::numeric_limits<double>::quiet_NaN();
  s.ranges[1] = std::numeric_limits<double>::infinity();
  s.ranges[2] = 0.05;  // below range_min
  s.ranges[3] = 10.0;  // at range_max: no return
  s.ranges[4] = -std::numeric_limits<double>::infinity();
  BeamSelection sel(60);
  EXPECT_EQ(sel.select(s, {0.1, 10.0}, false), 1U);
  EXPECT_EQ(sel.select(s, {0.1, 10.0}, true), 3U);  // inf and 10.0 kept as max-range
  int flagged = 0;
  for (const Beam& b : sel.beams()) {
    flagged += b.max_range ? 1 : 0;
    if (b.max_range) {
      EXPECT_EQ(b.range_m, 10.0);
    }
  }
  EXPECT_EQ(flagged, 2);
  EXPECT_EQ(sel.select(LaserScan{}, {0.1, 10.0}, true), 0U);  // empty scan
  EXPECT_EQ(sel.select(s, {5.0, 1.0}, true), 0U);             // empty window
}

TEST(BeamSelection, EndPointsGoThroughTheMountingPose) {
  LaserScan s = scan_of(4, 2.0);  // bearings -pi, -pi/2, 0, pi/2
  s.sensor_pose = {0.3, -0.1, core::kPi / 2};
  BeamSelection sel(4);
  ASSERT_EQ(sel.select(s, {0.1, 10.0}, false), 4U);
  const Beam& ahead = sel.beams()[2];  // bearing 0 in a sensor turned +90 deg: robot +y
  EXPECT_NEAR(ahead.end_x_m, 0.3, 1e-12);
  EXPECT_NEAR(ahead.end_y_m, 1.9, 1e-12);
  EXPECT_FLOAT_EQ(ahead.end_y, 1.9F);
}

TEST(RangeWindow, ConfigNarrowsTheScansLimitsButNeverWidensThem) {
  LaserScan s = scan_of(1, 1.0);
  EXPECT_EQ(range_window(s, -1.0, -1.0).max_m, 10.0);
  EXPECT_EQ(range_window(s, 0.5, 8.0).min_m, 0.5);
  EXPECT_EQ(range_window(s, 0.5, 8.0).max_m, 8.0);
  EXPECT_EQ(range_window(s, 0.05, 100.0).min_m, 0.1);
  EXPECT_EQ(range_window(s, 0.05, 100.0).max_m, 10.0);
}

}  // namespace
}  // namespace amr::localization
