#include "amr/localization/likelihood_field.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "amr/localization/beam_selection.hpp"
#include "amr/localization/random.hpp"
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

/// 8 m x 4 m at 0.1 m: free x < 3, a solid wall 3 <= x < 4, unknown beyond x >= 5 (free
/// between 4 and 5).
OccupancyGrid wall_and_unknown_map() {
  OccupancyGrid map(core::GridGeometry{80, 40, 0.1, {}}, core::kFreeCost);
  for (int y = 0; y < 40; ++y) {
    for (int x = 30; x < 40; ++x) {
      map.at({x, y}) = core::kLethalCost;
    }
    for (int x = 50; x < 80; ++x) {
      map.at({x, y}) = core::kUnknownCost;
    }
  }
  return map;
}

TEST(LikelihoodField, AnEndPointInsideAWallScoresItsDepthNotTheFace) {
  // nav2 scores every end point inside an obstacle at distance 0, the best score: a particle
  // whose beams go through the wall looks perfect. Here depth below the free surface counts.
  const OccupancyGrid map = wall_and_unknown_map();
  const LikelihoodFieldParams params{LikelihoodCombination::product, 0.5, 0.5, 0.2, 2.0};
  const LikelihoodFieldModel model(map, params);
  EXPECT_NEAR(model.distance_at({3.0, 2.0}), 0.0, 1e-6);  // the face
  EXPECT_NEAR(model.distance_at({3.3, 2.0}), 0.3, 1e-5);  // 0.3 m into the wall
  EXPECT_NEAR(model.distance_at({3.5, 2.0}), 0.5, 1e-5);  // its middle
  EXPECT_NEAR(model.distance_at({3.8, 2.0}), 0.2, 1e-5);  // near the back face (free behind)
  EXPECT_NEAR(model.distance_at({2.6, 2.0}), 0.4, 1e-5);  // in front of it, as before
  EXPECT_NEAR(model.distance_at({5.6, 2.0}), 0.6, 1e-5);  // 0.6 m into unknown space
  EXPECT_GT(model.hit_term_at({3.0, 2.0}), model.hit_term_at({3.3, 2.0}));
  EXPECT_NEAR(model.hit_term_at({3.3, 2.0}), model.hit_term_at({2.7, 2.0}), 1e-6);
}

TEST(LikelihoodField, ParticlesInAWallOrUnknownSpaceAreWeightedOut) {
  const OccupancyGrid map = wall_and_unknown_map();
  for (const auto combination :
       {LikelihoodCombination::nav2_cube_sum, LikelihoodCombination::product}) {
    LikelihoodFieldParams params;
    params.combination = combination;
    LikelihoodFieldModel model(map, params);
    // One beam straight ahead ending on the wall face for the particle at x = 2.
    LaserScan scan;
    scan.angle_min = 0.0;
    scan.angle_increment = 0.1;
    scan.range_min = 0.1;
    scan.range_max = 10.0;
    scan.ranges = {1.0};
    BeamSelection selection(2);
    ASSERT_EQ(selection.select(scan, {0.1, 10.0}, false), 1U);
    std::vector<Particle> particles{{{2.0, 2.0, 0.0}, 0.25},    // free: its beam ends on the face
                                    {{3.5, 2.0, 0.0}, 0.25},    // inside the wall
                                    {{6.0, 2.0, 0.0}, 0.25},    // in unknown space
                                    {{-1.0, 2.0, 0.0}, 0.25}};  // off the map
    std::vector<double> scratch(particles.size());
    const SensorWeights w = model.weigh(particles, selection.beams(), 10.0, scratch);
    EXPECT_GT(particles[0].weight, 0.0);
    EXPECT_EQ(particles[1].weight, 0.0);
    EXPECT_EQ(particles[2].weight, 0.0);
    EXPECT_EQ(particles[3].weight, 0.0);
    EXPECT_EQ(w.particles_weighed, 1U);
    EXPECT_DOUBLE_EQ(w.total, particles[0].weight);

    // None in free space: all are weighed rather than all zeroed.
    std::vector<Particle> stuck{{{3.5, 2.0, 0.0}, 0.5}, {{3.2, 2.0, 0.0}, 0.5}};
    const SensorWeights s = model.weigh(stuck, selection.beams(), 10.0, scratch);
    EXPECT_GT(stuck[0].weight, 0.0);
    EXPECT_GT(stuck[1].weight, 0.0);
    EXPECT_GT(s.total, 0.0);
  }
}

TEST(LikelihoodField, BeamSkippingDropsBeamsOnUnmappedObstaclesOnly) {
  // A room the map knows, and a box in the world that it does not.
  const OccupancyGrid map = testing::make_test_map();
  OccupancyGrid world = map;
  for (int y = 60; y < 80; ++y) {
    for (int x = 90; x < 110; ++x) {
      world.at({x, y}) = core::kLethalCost;  // 1 m box at (3.5..4.5, 2.5..3.5)
    }
  }
  const core::Pose2 truth{2.0, 3.0, 0.0};
  LaserScan scan = testing::make_scan_template();
  testing::Lidar lidar(world, 3, 0.0);
  lidar.measure(truth, scan);
  BeamSelection selection(60);
  ASSERT_GT(selection.select(scan, {scan.range_min, scan.range_max}, false), 50U);
  std::vector<Particle> particles;
  Rng rng(4);
  for (int i = 0; i < 200; ++i) {
    particles.push_back(
        {{truth.x + rng.gaussian(0.02), truth.y + rng.gaussian(0.02), rng.gaussian(0.01)}, 1.0});
  }
  std::vector<double> scratch(particles.size());
  LikelihoodFieldParams params;
  params.combination = LikelihoodCombination::product;
  params.sigma_hit_m = 0.1;
  params.beam_skip = {true, 0.5, 0.3, 0.9};
  LikelihoodFieldModel skipping(map, params);
  skipping.reserve_beam_skip(particles.size(), 60);
  const SensorWeights w = skipping.weigh(particles, selection.beams(), scan.range_max, scratch);
  // The box fills atan(0.5 / 1.5) * 2 = 37 degrees of the view: 6 of the 60 beams, all more
  // than beam_skip_distance in front of the wall behind it.
  EXPECT_GE(w.beams_skipped, 4U);
  EXPECT_LE(w.beams_skipped, 8U);
  EXPECT_EQ(w.beams_used + w.beams_skipped, selection.beams().size());

  // Switched off for an update: every beam counts.
  skipping.set_beam_skip_active(false);
  EXPECT_EQ(skipping.weigh(particles, selection.beams(), scan.range_max, scratch).beams_skipped,
            0U);
  skipping.set_beam_skip_active(true);

  // A cloud spread over the whole map agrees on nothing: at error_threshold or more skipped
  // beams every beam is used (nav2's error condition), so it is not told that it fits.
  std::vector<Particle> lost;
  for (int i = 0; i < 200; ++i) {
    lost.push_back({{rng.uniform(0.0, 18.0), rng.uniform(0.0, 11.0), rng.uniform(-3.0, 3.0)}, 1.0});
  }
  const SensorWeights l = skipping.weigh(lost, selection.beams(), scan.range_max, scratch);
  EXPECT_EQ(l.beams_skipped, 0U);
  EXPECT_EQ(l.beams_used, selection.beams().size());

  // Without the buffers (reserve_beam_skip not called) nothing is skipped.
  LikelihoodFieldModel unreserved(map, params);
  EXPECT_EQ(unreserved.weigh(particles, selection.beams(), scan.range_max, scratch).beams_skipped,
            0U);
}

}  // namespace
}  // namespace amr::localization
