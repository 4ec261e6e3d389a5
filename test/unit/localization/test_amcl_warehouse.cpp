// Tracking in warehouse scenes with the compiled-in defaults (= config/robot.yaml): a long
// feature-poor corridor, a symmetric rack hall and a crowded aisle with eight robots in view,
// 2 cm scan noise and wheel-like odometry errors. Tracking from a known start must hold to
// 5 cm RMS and never jump (15 cm worst) - in the rack hall a jump would be to a symmetric twin.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "amr/localization/amcl.hpp"
#include "sim_fixture.hpp"
#include "warehouse_scenes.hpp"

namespace amr::localization {
namespace {

struct Run {
  double rmse_m = 0.0;
  double worst_m = 0.0;
  int updates = 0;
  std::size_t excluded = 0;  ///< beams dropped as hitting another robot, over the run
  int uncertain = 0;         ///< updates whose health said "uncertain"
};

/// Drives the scene's route once. With `fleet_aware` AMCL gets the other robots' discs at each
/// scan's time (what the robot node hands it from /multi_robot).
Run drive(const testing::Scene& scene, const config::AmclConfig& c, std::uint64_t seed,
          bool fleet_aware) {
  Amcl amcl(c, scene.map, seed);
  testing::SceneLidar lidar(scene, seed + 1);
  testing::Odometry odom({1.0, 2.0, 0.5}, seed + 2);
  LaserScan scan = testing::make_warehouse_scan_template();
  const Eigen::Matrix3d cov = Eigen::Vector3d(0.05 * 0.05, 0.05 * 0.05, 0.03 * 0.03).asDiagonal();
  EXPECT_TRUE(amcl.set_initial_pose(scene.route.front(), cov).ok());
  std::vector<RobotDisc> discs;
  Run run;
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < scene.route.size(); ++i) {
    const double t = static_cast<double>(i) * testing::Scene::kStep;
    if (i > 0) {
      odom.step(scene.route[i - 1], scene.route[i]);
    }
    lidar.measure(scene.route[i], t, scan);
    discs.clear();
    if (fleet_aware) {
      for (const testing::Shuttle& o : scene.others) {
        discs.push_back({o.at(t).position(), o.radius_m});
      }
    }
    if (!amcl.update(odom.pose(), scan, discs).updated()) {
      continue;
    }
    const double e = core::distance(amcl.estimate().pose.position(), scene.route[i].position());
    sum_sq += e * e;
    run.worst_m = std::max(run.worst_m, e);
    ++run.updates;
    run.excluded += amcl.health().beams_excluded_fleet;
    run.uncertain += amcl.health().uncertain ? 1 : 0;
    if (std::getenv("AMCL_TRACE") != nullptr && (amcl.health().uncertain || e > 0.05)) {
      const LocalizationHealth& h = amcl.health();
      std::printf("  %s t=%.1f err %.3f std %.3f %.3f %.3f explained %.2f cluster %.2f %s\n",
                  scene.name, t, e, std::sqrt(h.cov_xx), std::sqrt(h.cov_yy), std::sqrt(h.cov_yaw),
                  h.explained_fraction, h.cluster_weight, h.uncertain ? "UNCERTAIN" : "");
    }
  }
  run.rmse_m = run.updates > 0 ? std::sqrt(sum_sq / run.updates) : 0.0;
  return run;
}

struct Summary {
  double rmse_mean_m = 0.0;
  double rmse_max_m = 0.0;
  double worst_m = 0.0;
  std::size_t excluded = 0;
  int uncertain = 0;
  int updates = 0;
};

Summary drive_seeds(const testing::Scene& scene, const config::AmclConfig& c, bool fleet_aware) {
  Summary s;
  const std::vector<std::uint64_t> seeds{101, 202, 303};
  for (const std::uint64_t seed : seeds) {
    const Run r = drive(scene, c, seed, fleet_aware);
    s.rmse_mean_m += r.rmse_m / static_cast<double>(seeds.size());
    s.rmse_max_m = std::max(s.rmse_max_m, r.rmse_m);
    s.worst_m = std::max(s.worst_m, r.worst_m);
    s.excluded += r.excluded;
    s.uncertain += r.uncertain;
    s.updates += r.updates;
  }
  std::printf(
      "%-14s %zu robots, %s: RMSE mean %.4f m, max %.4f m, worst error %.4f m, "
      "%d updates, %zu beams excluded (fleet), %d uncertain\n",
      scene.name, scene.others.size(), fleet_aware ? "fleet-aware" : "fleet-blind", s.rmse_mean_m,
      s.rmse_max_m, s.worst_m, s.updates, s.excluded, s.uncertain);
  return s;
}

class WarehouseTracking : public ::testing::TestWithParam<const char*> {
 protected:
  static testing::Scene scene(const std::string& name) {
    if (name == "corridor") {
      return testing::make_corridor();
    }
    if (name == "rack_hall") {
      return testing::make_rack_hall();
    }
    return testing::make_crowded_aisle();
  }
};

TEST_P(WarehouseTracking, HoldsFiveCentimetresRmsAndNeverJumps) {
  const testing::Scene s = scene(GetParam());
  ASSERT_GT(s.route.size(), 300U);
  const Summary r = drive_seeds(s, config::AmclConfig{}, true);
  EXPECT_GT(r.updates, 150);
  EXPECT_LE(r.rmse_mean_m, 0.05);
  EXPECT_LE(r.rmse_max_m, 0.05 * 1.5);
  EXPECT_LE(r.worst_m, 0.15);  // a symmetric twin, or a slide along the corridor, is metres
  EXPECT_GT(r.excluded, 0U);   // the other robots were in view and were recognised
  EXPECT_EQ(r.uncertain, 0);   // tracking held, so health must not cry wolf
}

INSTANTIATE_TEST_SUITE_P(Scenes, WarehouseTracking,
                         ::testing::Values("corridor", "rack_hall", "crowded_aisle"));

TEST(WarehouseTracking, TheCorridorNeedsTheFleetAwareUpdate) {
  // Two robots parked in door recesses turn the recesses into flat wall, and a fleet-blind
  // filter matches the next recess instead: it slides along the corridor. Beam skipping off,
  // to see the fleet-aware update alone.
  const testing::Scene s = testing::make_corridor();
  config::AmclConfig c;
  c.do_beamskip = false;
  const Summary blind = drive_seeds(s, c, false);
  const Summary aware = drive_seeds(s, c, true);
  EXPECT_EQ(blind.excluded, 0U);
  EXPECT_GT(aware.excluded, 0U);
  EXPECT_GT(blind.worst_m, 0.15);  // the slide the fleet-aware update prevents
  EXPECT_LE(aware.worst_m, 0.15);
  EXPECT_LT(aware.rmse_mean_m, 0.5 * blind.rmse_mean_m);
}

}  // namespace
}  // namespace amr::localization
