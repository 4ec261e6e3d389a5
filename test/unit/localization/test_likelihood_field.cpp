#include "amr/localization/likelihood_field.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "amr/localization/beam_selection.hpp"
#include "sim_fixture.hpp"

namespace amr::localization {
namespace {

TEST(DistanceField, MatchesBruteForceOnARandomMap) {
  OccupancyGrid map(core::GridGeometry{37, 23, 0.1, {0.0, 0.0, 0.0}}, core::kFreeCost);
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> cx(0, 36);
  std::uniform_int_distribution<int> cy(0, 22);
  for (int i = 0; i < 12; ++i) {
    map.at({cx(rng), cy(rng)}) = core::kLethalCost;
  }
  map.at({3, 3}) = core::kUnknownCost;  // unknown is not an obstacle
  const core::Grid<float> d = obstacle_distance_field(map, 1.5);
  for (int y = 0; y < 23; ++y) {
    for (int x = 0; x < 37; ++x) {
      double best = 1e9;
      for (int oy = 0; oy < 23; ++oy) {
        for (int ox = 0; ox < 37; ++ox) {
          if (is_occupied(map.at({ox, oy}))) {
            best = std::min(best, std::hypot(ox - x, oy - y) * 0.1);
          }
        }
      }
      EXPECT_NEAR(d.at({x, y}), std::min(best, 1.5), 1e-5) << x << "," << y;
    }
  }
}

TEST(DistanceField, AMapWithoutObstaclesIsMaxDistanceEverywhere) {
  const OccupancyGrid map(core::GridGeometry{8, 5, 0.05, {}}, core::kFreeCost);
  const core::Grid<float> d = obstacle_distance_field(map, 2.0);
  for (std::size_t i = 0; i < d.size(); ++i) {
    EXPECT_FLOAT_EQ(d[i], 2.0F);
  }
}

TEST(LikelihoodField, ScoresEndPointsByTheDistanceToTheWallFace) {
  // A wall filling x in [1.0, 1.1): its face is at x = 1.0.
  OccupancyGrid map(core::GridGeometry{40, 20, 0.1, {}}, core::kFreeCost);
  for (int y = 0; y < 20; ++y) {
    map.at({10, y}) = core::kLethalCost;
  }
  const LikelihoodFieldParams params{LikelihoodCombination::nav2_cube_sum, 0.5, 0.5, 0.2, 2.0};
  const LikelihoodFieldModel model(map, params);
  const auto expected = [&](double d) { return 0.5 * std::exp(-d * d / (2 * 0.2 * 0.2)); };
  EXPECT_NEAR(model.hit_term_at({1.0, 1.03}), expected(0.0), 1e-6);  // on the face
  EXPECT_NEAR(model.hit_term_at({0.9, 1.0}), expected(0.1), 1e-6);   // one cell before it
  EXPECT_NEAR(model.hit_term_at({0.6, 1.0}), expected(0.4), 1e-6);
  EXPECT_NEAR(model.hit_term_at({1.05, 1.0}), expected(0.0), 1e-6);  // inside the wall
  EXPECT_NEAR(model.hit_term_at({-5.0, 1.0}), expected(2.0), 1e-6);  // off the map
}

TEST(LikelihoodField, TheTruePoseScoresBestUnderBothCombinations) {
  const OccupancyGrid map = testing::make_test_map();
  LaserScan scan = testing::make_scan_template();
  testing::Lidar lidar(map, 1, 0.0);
  const core::Pose2 truth{6.6, 3.0, 0.4};
  lidar.measure(truth, scan);
  BeamSelection selection(60);
  ASSERT_GT(selection.select(scan, {scan.range_min, scan.range_max}, false), 50U);
  for (const auto combination :
       {LikelihoodCombination::nav2_cube_sum, LikelihoodCombination::product}) {
    LikelihoodFieldParams params;
    params.combination = combination;
    params.sigma_hit_m = 0.1;
    LikelihoodFieldModel model(map, params);
    std::vector<Particle> particles;
    for (const core::Pose2 offset :
         {core::Pose2{0, 0, 0}, core::Pose2{0.05, 0, 0}, core::Pose2{0, -0.05, 0},
          core::Pose2{0, 0, 0.03}, core::Pose2{0.3, 0.2, 0.1}}) {
      particles.push_back({core::compose(truth, offset), 0.2});
    }
    std::vector<double> scratch(particles.size());
    const SensorWeights w = model.weigh(particles, selection.beams(), scan.range_max, scratch);
    double sum = 0.0;
    for (std::size_t i = 1; i < particles.size(); ++i) {
      EXPECT_GT(particles[0].weight, particles[i].weight) << static_cast<int>(combination) << i;
      sum += particles[i].weight;
    }
    EXPECT_NEAR(w.total, sum + particles[0].weight, 1e-9 * w.total);
    EXPECT_GT(w.best_fit, 0.0);
  }
}

}  // namespace
}  // namespace amr::localization
