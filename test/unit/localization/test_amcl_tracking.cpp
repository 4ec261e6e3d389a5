// End-to-end accuracy of the filter on simulated scans: tracking, recovery from a wrong
// initial guess, global localization and KLD adaptation.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "amr/core/angles.hpp"
#include "amr/localization/amcl.hpp"
#include "sim_fixture.hpp"

namespace amr::localization {
namespace {

using testing::Lidar;
using testing::make_route;
using testing::make_scan_template;
using testing::make_test_map;
using testing::Odometry;

struct Error {
  double position_m;
  double yaw_rad;
};

Error error_of(const PoseEstimate& e, const core::Pose2& truth) {
  return {core::distance(e.pose.position(), truth.position()),
          std::abs(core::shortest_angular_distance(truth.yaw, e.pose.yaw))};
}

/// nav2's "likelihood_field" (1 + sum pz^3) is flat: it needs a motion model tuned to this
/// robot's odometry (good to ~1-2 %) and a sigma_hit near the lidar's noise to track to a few
/// centimetres. Everything else is the default.
config::AmclConfig cube_sum_config() {
  config::AmclConfig c;
  c.laser_model_type = "likelihood_field";
  c.alpha1 = 0.01;
  c.alpha2 = 0.01;
  c.alpha3 = 0.01;
  c.alpha4 = 0.01;
  c.sigma_hit = 0.1;
  return c;
}

/// "likelihood_field_prob" (the product of the beams' pz): the compiled-in defaults, which
/// config/robot.yaml ships too.
config::AmclConfig product_config() {
  config::AmclConfig c;
  c.laser_model_type = "likelihood_field_prob";
  return c;
}

class AmclSim : public ::testing::Test {
 protected:
  AmclSim() : map_(make_test_map()), route_(make_route()), scan_(make_scan_template()) {}

  /// Drives route[from..to), calling update() on every 0.1 s scan; `on_update` sees each
  /// filter update with the update number (1-based) and the true pose.
  template <class OnUpdate>
  int drive(Amcl& amcl, Lidar& lidar, Odometry& odom, std::size_t from, std::size_t to,
            OnUpdate&& on_update, std::size_t shift = 0) {
    int updates = 0;
    for (std::size_t i = from; i < to; ++i) {
      // `shift` moves the robot along the route without odometry noticing (a kidnapping).
      const std::size_t k = (i + shift) % route_.size();
      const std::size_t prev = (i + shift + route_.size() - 1) % route_.size();
      const core::Pose2 truth = route_[k];
      const core::Pose2 truth_prev = route_[prev];
      if (i != from) {
        odom.step(truth_prev, truth);
      }
      lidar.measure(truth, scan_);
      if (amcl.update(odom.pose(), scan_).updated()) {
        ++updates;
        if (!on_update(updates, truth)) {
          break;
        }
      }
    }
    return updates;
  }

  OccupancyGrid map_;
  std::vector<core::Pose2> route_;
  LaserScan scan_;
};

class AmclTracking : public AmclSim, public ::testing::WithParamInterface<const char*> {};

TEST_P(AmclTracking, TracksA30MetreRouteWithinFiveCentimetresAndTwoDegreesRms) {
  ASSERT_GE(testing::route_length(route_), 30.0);
  const config::AmclConfig c =
      std::string(GetParam()) == "likelihood_field" ? cube_sum_config() : product_config();
  Amcl amcl(c, map_, 7);
  Lidar lidar(map_, 11);
  Odometry odom({3.0, -2.0, 1.0}, 13);
  Eigen::Matrix3d cov = Eigen::Vector3d(0.05 * 0.05, 0.05 * 0.05, 0.03 * 0.03).asDiagonal();
  ASSERT_TRUE(amcl.set_initial_pose(route_.front(), cov).ok());

  double sum_sq_d = 0.0;
  double sum_sq_a = 0.0;
  double worst_d = 0.0;
  int n = 0;
  drive(amcl, lidar, odom, 0, route_.size(), [&](int, const core::Pose2& truth) {
    const Error e = error_of(amcl.estimate(), truth);
    sum_sq_d += e.position_m * e.position_m;
    sum_sq_a += e.yaw_rad * e.yaw_rad;
    worst_d = std::max(worst_d, e.position_m);
    ++n;
    return true;
  });
  ASSERT_GT(n, 100);  // one update per 0.25 m over 34 m
  const double rms_d = std::sqrt(sum_sq_d / n);
  const double rms_a = std::sqrt(sum_sq_a / n);
  std::printf(
      "tracking (%s): %d updates over %.1f m, RMS %.4f m / %.3f deg, worst %.4f m, "
      "%d particles at the end\n",
      GetParam(), n, testing::route_length(route_), rms_d, core::rad_to_deg(rms_a), worst_d,
      amcl.estimate().particle_count);
  EXPECT_LT(rms_d, 0.05);
  EXPECT_LT(rms_a, core::deg_to_rad(2.0));
  // Confident tracking lets KLD shrink the set from max_particles.
  EXPECT_LT(amcl.estimate().particle_count, amcl.config().max_particles);
}

INSTANTIATE_TEST_SUITE_P(BothLikelihoodFields, AmclTracking,
                         ::testing::Values("likelihood_field", "likelihood_field_prob"));

TEST_F(AmclSim, RecoversFromAOneMetreThirtyDegreeWrongGuessWithinTwentyUpdates) {
  Amcl amcl(product_config(), map_, 21);
  Lidar lidar(map_, 23);
  Odometry odom({0.0, 0.0, 0.0}, 29);
  const core::Pose2 start = route_.front();
  const core::Pose2 guess{start.x + 0.8, start.y - 0.6, start.yaw + core::deg_to_rad(30.0)};
  // The uncertainty an operator's "2D pose estimate" click carries (nav2's defaults scaled).
  Eigen::Matrix3d cov = Eigen::Vector3d(0.5 * 0.5, 0.5 * 0.5, 0.35 * 0.35).asDiagonal();
  ASSERT_TRUE(amcl.set_initial_pose(guess, cov).ok());
  ASSERT_GT(error_of(amcl.estimate(), start).position_m, 0.9);

  int recovered_at = -1;
  int bad_after = 0;
  drive(amcl, lidar, odom, 0, route_.size() / 2, [&](int update, const core::Pose2& truth) {
    const Error e = error_of(amcl.estimate(), truth);
    const bool good = e.position_m < 0.1 && e.yaw_rad < core::deg_to_rad(3.0);
    if (std::getenv("AMCL_TRACE") != nullptr) {
      std::printf("  update %d: %.3f m %.2f deg, %d particles, %d clusters\n", update, e.position_m,
                  core::rad_to_deg(e.yaw_rad), amcl.estimate().particle_count,
                  amcl.estimate().cluster_count);
    }
    if (good && recovered_at < 0) {
      recovered_at = update;
    } else if (!good && recovered_at >= 0) {
      ++bad_after;
    }
    return true;
  });
  std::printf("recovery from (1.0 m, 30 deg): within 10 cm / 3 deg after %d updates\n",
              recovered_at);
  ASSERT_GT(recovered_at, 0);
  EXPECT_LE(recovered_at, 20);
  EXPECT_EQ(bad_after, 0);  // and it stays there
}

config::AmclConfig global_config() {
  config::AmclConfig c = product_config();
  c.max_particles = 10000;
  c.min_particles = 500;
  c.recovery_alpha_slow = 0.001;
  c.recovery_alpha_fast = 0.1;
  return c;
}

TEST_F(AmclSim, GlobalLocalizationConvergesInANonSymmetricMap) {
  Amcl amcl(global_config(), map_, 31);
  Lidar lidar(map_, 37);
  Odometry odom({0.0, 0.0, 0.0}, 41);
  ASSERT_TRUE(amcl.global_localization().ok());
  EXPECT_EQ(amcl.estimate().particle_count, 10000);
  EXPECT_GT(amcl.estimate().cluster_count, 1);

  int converged_at = -1;
  int bad_after = 0;
  drive(amcl, lidar, odom, 0, route_.size(), [&](int update, const core::Pose2& truth) {
    const Error e = error_of(amcl.estimate(), truth);
    const bool good = e.position_m < 0.1 && e.yaw_rad < core::deg_to_rad(3.0);
    if (good && converged_at < 0) {
      converged_at = update;
    } else if (!good && converged_at >= 0) {
      ++bad_after;
    }
    return true;
  });
  std::printf("global localization: within 10 cm / 3 deg after %d updates, %d particles at end\n",
              converged_at, amcl.estimate().particle_count);
  ASSERT_GT(converged_at, 0);
  EXPECT_LE(converged_at, 40);
  EXPECT_EQ(bad_after, 0);
  EXPECT_GT(amcl.estimate().cluster_weight, 0.9);
}

TEST_F(AmclSim, KldShrinksTheSetWhenConfidentAndGrowsItWhenLost) {
  Amcl amcl(global_config(), map_, 43);
  Lidar lidar(map_, 47);
  Odometry odom({0.0, 0.0, 0.0}, 53);
  Eigen::Matrix3d cov = Eigen::Vector3d(0.1 * 0.1, 0.1 * 0.1, 0.05 * 0.05).asDiagonal();
  ASSERT_TRUE(amcl.set_initial_pose(route_.front(), cov).ok());
  EXPECT_EQ(amcl.estimate().particle_count, 10000);

  const std::size_t half = route_.size() / 2;
  drive(amcl, lidar, odom, 0, half, [&](int update, const core::Pose2& truth) {
    if (std::getenv("AMCL_TRACE") != nullptr) {
      const Error e = error_of(amcl.estimate(), truth);
      std::printf("  update %d: %.3f m %.2f deg, %d particles, w_slow %.4g w_fast %.4g\n", update,
                  e.position_m, core::rad_to_deg(e.yaw_rad), amcl.estimate().particle_count,
                  amcl.w_slow(), amcl.w_fast());
    }
    return true;
  });
  const int confident = amcl.estimate().particle_count;
  std::printf("KLD: %d particles while tracking\n", confident);
  EXPECT_LT(confident, 2000);

  // Kidnap: the robot is carried a third of the route further on (about 11 m, turned); its
  // odometry does not notice. The scans stop matching, w_fast falls below w_slow, random
  // particles come in and the histogram fills: KLD asks for many more particles.
  int most = confident;
  Error after{};
  drive(
      amcl, lidar, odom, half, half + 300,
      [&](int update, const core::Pose2& truth) {
        most = std::max(most, amcl.estimate().particle_count);
        after = error_of(amcl.estimate(), truth);
        if (std::getenv("AMCL_TRACE") != nullptr) {
          const Error e = error_of(amcl.estimate(), truth);
          std::printf("  update %d: %.3f m %.2f deg, %d particles, w_slow %.4g w_fast %.4g\n",
                      update, e.position_m, core::rad_to_deg(e.yaw_rad),
                      amcl.estimate().particle_count, amcl.w_slow(), amcl.w_fast());
        }
        return true;
      },
      route_.size() / 3);
  std::printf("KLD: up to %d particles after a kidnapping, %d once found again (%.3f m off)\n",
              most, amcl.estimate().particle_count, after.position_m);
  EXPECT_GT(most, 3 * confident);
  // Random injection found the robot again and the set shrank back.
  EXPECT_LT(after.position_m, 0.1);
  EXPECT_LT(amcl.estimate().particle_count, most / 2);
}

}  // namespace
}  // namespace amr::localization
