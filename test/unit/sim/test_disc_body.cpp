#include "amr/sim/disc_body.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace amr::sim {
namespace {

TEST(DiscBody, StraightAndCircle) {
  DiscBody body;
  for (int i = 0; i < 100; ++i) {
    body.advance(0.5, 0.5, 0.4, 0.01);
  }
  EXPECT_NEAR(body.pose.x, 0.5, 1e-12);
  EXPECT_NEAR(body.pose.y, 0.0, 1e-12);
  EXPECT_NEAR(body.velocity.v, 0.5, 1e-12);

  DiscBody turning;
  // left 0.3, right 0.5 on a 0.4 m track: v 0.4, w 0.5, radius 0.8; a full circle in 4 pi s.
  const int steps = 10000;
  for (int i = 0; i < steps; ++i) {
    turning.advance(0.3, 0.5, 0.4, 4.0 * M_PI / steps);
  }
  EXPECT_NEAR(turning.pose.x, 0.0, 1e-9);
  EXPECT_NEAR(turning.pose.y, 0.0, 1e-9);
}

}  // namespace
}  // namespace amr::sim
