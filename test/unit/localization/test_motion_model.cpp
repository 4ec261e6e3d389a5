#include "amr/localization/motion_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "amr/core/angles.hpp"

namespace amr::localization {
namespace {

TEST(DiffDriveMotionModel, WithoutNoiseMovesEveryParticleByTheOdometryStepInItsOwnFrame) {
  const DiffDriveMotionModel model({0.0, 0.0, 0.0, 0.0});
  Rng rng(1);
  // Odometry frame rotated against the map: the step is applied relative to each particle.
  const core::Pose2 before{10.0, -3.0, 1.0};
  const core::Pose2 step{0.4, 0.1, 0.3};
  const core::Pose2 after = core::compose(before, step);
  std::vector<Particle> particles{{{0.0, 0.0, 0.0}, 1.0}, {{2.0, 1.0, -2.5}, 1.0}};
  model.apply(before, after, particles, rng);
  const core::Pose2 a = core::compose({0.0, 0.0, 0.0}, step);
  const core::Pose2 b = core::compose({2.0, 1.0, -2.5}, step);
  EXPECT_NEAR(particles[0].pose.x, a.x, 1e-12);
  EXPECT_NEAR(particles[0].pose.y, a.y, 1e-12);
  EXPECT_NEAR(particles[0].pose.yaw, a.yaw, 1e-12);
  EXPECT_NEAR(particles[1].pose.x, b.x, 1e-12);
  EXPECT_NEAR(particles[1].pose.y, b.y, 1e-12);
  EXPECT_NEAR(core::shortest_angular_distance(particles[1].pose.yaw, b.yaw), 0.0, 1e-12);
}

TEST(DiffDriveMotionModel, SpreadFollowsTheAlphas) {
  const double trans = 1.0;
  const double alpha3 = 0.04;  // translation noise from translation: sigma = 0.2 m
  const DiffDriveMotionModel model({0.0, 0.0, alpha3, 0.0});
  Rng rng(2);
  std::vector<Particle> particles(20000);
  model.apply({0, 0, 0}, {trans, 0, 0}, particles, rng);
  double mean = 0.0;
  double sq = 0.0;
  for (const Particle& p : particles) {
    mean += p.pose.x;
    sq += p.pose.x * p.pose.x;
    EXPECT_EQ(p.pose.y, 0.0);  // no rotation noise configured
  }
  mean /= 20000.0;
  const double sigma = std::sqrt(sq / 20000.0 - mean * mean);
  EXPECT_NEAR(mean, 1.0, 0.01);
  EXPECT_NEAR(sigma, std::sqrt(alpha3) * trans, 0.01);
}

TEST(DiffDriveMotionModel, DrivingBackwardsIsNotTreatedAsAHalfTurn) {
  // nav2: rotation noise uses min(|rot|, |rot - pi|), so reversing 0.5 m with alpha1 only
  // (rotation noise from rotation) stays sharp.
  const DiffDriveMotionModel model({0.5, 0.0, 0.0, 0.0});
  Rng rng(3);
  std::vector<Particle> particles(1000);
  model.apply({0, 0, 0}, {-0.5, 0, 0}, particles, rng);
  for (const Particle& p : particles) {
    EXPECT_NEAR(p.pose.x, -0.5, 1e-9);
    EXPECT_NEAR(p.pose.yaw, 0.0, 1e-9);
  }
}

TEST(DiffDriveMotionModel, ATurnOnTheSpotOnlyRotates) {
  const DiffDriveMotionModel model({0.0, 0.0, 0.0, 0.0});
  Rng rng(4);
  std::vector<Particle> particles{{{1.0, 2.0, 3.0}, 1.0}};
  model.apply({5, 5, 0.2}, {5.001, 5.0, 1.2}, particles, rng);  // 1 mm: below the 1 cm cut
  EXPECT_NEAR(core::shortest_angular_distance(3.0 + 1.0, particles[0].pose.yaw), 0.0, 1e-9);
}

TEST(Rng, IsReproducibleAndRoughlyNormal) {
  Rng a(42);
  Rng b(42);
  double sum = 0.0;
  double sq = 0.0;
  for (int i = 0; i < 100000; ++i) {
    const double x = a.gaussian(2.0);
    EXPECT_EQ(x, b.gaussian(2.0));
    sum += x;
    sq += x * x;
  }
  EXPECT_NEAR(sum / 1e5, 0.0, 0.03);
  EXPECT_NEAR(std::sqrt(sq / 1e5), 2.0, 0.03);
  for (int i = 0; i < 1000; ++i) {
    const double u = a.uniform();
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
    EXPECT_LT(a.below(7), 7U);
  }
}

}  // namespace
}  // namespace amr::localization
