// AMCL update cost: motion model + sensor model + KLD/low-variance resampling + clustering,
// for 500 / 2000 / 10000 particles and 60 beams. Target: 2000 x 60 under 1 ms.
//
// BM_AmclUpdate/N      one full update() while tracking (nav2's default likelihood_field)
// BM_AmclUpdateProb/N  the same with likelihood_field_prob (what robot.yaml ships)
// BM_AmclUpdateLost/N  a filter that never converges: a wide cloud and odometry that does not
//                      match the scans (the worst case for KLD binning and clustering)
// BM_AmclUpdateFleet/N BM_AmclUpdate with 8 other robots in view, handed to the fleet-aware
//                      update (their discs are in the scans too); target <= 1.2x BM_AmclUpdate
// BM_AmclUpdateProbFleet/N  the same with likelihood_field_prob (the default) and beam skipping
// BM_AmclUpdateFleetNoHit/N BM_AmclUpdate handed 8 robots that no beam reaches (outside the
//                      map): every beam is tested against every disc and none is dropped, so
//                      this is the exclusion's whole overhead on the same work
// BM_LikelihoodField/N  the sensor model alone, the baseline the update is compared with
// BM_CastScan           the simulator lidar: one 360-beam scan on the test map
// Counter beam_evals_per_s = particles x beams per second of wall time.
// The particle count is held at N (min_particles = max_particles = N).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "amr/localization/amcl.hpp"
#include "sim_fixture.hpp"

namespace amr::localization {
namespace {

constexpr int kBeams = 60;

struct World {
  OccupancyGrid map = testing::make_test_map();
  std::vector<core::Pose2> route = testing::make_route();
};

const World& world() {
  static const World kWorld;
  return kWorld;
}

/// Scans along the loop every 0.3 m (so every call passes update_min_d) with the route poses
/// as odometry: the filter tracks, as it does on a robot.
struct Drive {
  std::vector<LaserScan> scans;
  std::vector<core::Pose2> odom;
  std::vector<std::vector<RobotDisc>> fleet;  ///< 8 robots around each pose, in its scan
};

/// Eight robots (0.35 m discs) 1.8-4.5 m around `p`: ahead, behind, on both sides.
std::vector<RobotDisc> fleet_around(const core::Pose2& p) {
  std::vector<RobotDisc> out;
  for (const core::Pose2 offset :
       {core::Pose2{2.5, 0.4, 0.0}, core::Pose2{4.5, -0.5, 0.0}, core::Pose2{-2.5, -0.4, 0.0},
        core::Pose2{-4.5, 0.5, 0.0}, core::Pose2{0.3, 1.8, 0.0}, core::Pose2{-0.3, -1.8, 0.0},
        core::Pose2{3.0, 2.0, 0.0}, core::Pose2{-3.0, -2.0, 0.0}}) {
    out.push_back({core::compose(p, offset).position(), 0.35});
  }
  return out;
}

/// The scan of `truth` with the discs in it (ray-disc intersection after the map cast).
void add_discs(const core::Pose2& truth, std::span<const RobotDisc> discs, LaserScan& scan) {
  const core::Pose2 sensor = core::compose(truth, scan.sensor_pose);
  for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
    const double a = sensor.yaw + scan.bearing(i);
    const core::Vec2 dir{std::cos(a), std::sin(a)};
    for (const RobotDisc& d : discs) {
      const core::Vec2 m = sensor.position() - d.center;
      const double b = core::dot(m, dir);
      const double c = core::dot(m, m) - d.radius_m * d.radius_m;
      if (c > 0.0 && b < 0.0 && b * b - c >= 0.0) {
        scan.ranges[i] = std::min(scan.ranges[i], -b - std::sqrt(b * b - c));
      }
    }
  }
}

enum class FleetKind { none, in_view, out_of_reach };

Drive make_drive(FleetKind kind) {
  Drive out;
  testing::Lidar lidar(world().map, 5);
  const auto& route = world().route;
  for (std::size_t i = 0; i + 6 < route.size(); i += 6) {
    LaserScan s = testing::make_scan_template();
    lidar.measure(route[i], s);
    std::vector<RobotDisc> fleet;
    if (kind == FleetKind::in_view) {
      fleet = fleet_around(route[i]);
      add_discs(route[i], fleet, s);
    } else if (kind == FleetKind::out_of_reach) {
      fleet = fleet_around({route[i].x + 100.0, route[i].y + 100.0, route[i].yaw});
    }
    out.fleet.push_back(std::move(fleet));
    out.scans.push_back(std::move(s));
    out.odom.push_back(route[i]);
  }
  return out;
}

const Drive& drive(FleetKind kind = FleetKind::none) {
  static const Drive kDrive = make_drive(FleetKind::none);
  static const Drive kInView = make_drive(FleetKind::in_view);
  static const Drive kOutOfReach = make_drive(FleetKind::out_of_reach);
  return kind == FleetKind::in_view ? kInView
                                    : (kind == FleetKind::out_of_reach ? kOutOfReach : kDrive);
}

/// `spread`: start from a 0.5 m / 0.3 rad cloud and feed odometry that does not match the
/// scans, so the filter never converges (the worst case: many bins and clusters).
void run_update(benchmark::State& state, const char* model, bool lost,
                FleetKind fleet = FleetKind::none) {
  const auto n = static_cast<int>(state.range(0));
  config::AmclConfig c;
  c.min_particles = n;  // hold the count at N
  c.max_particles = n;
  c.max_beams = kBeams;
  c.laser_model_type = model;
  Amcl amcl(c, world().map, 3);
  const Drive& d = drive(fleet);
  const Eigen::Matrix3d cov =
      lost ? Eigen::Matrix3d(Eigen::Vector3d(0.25, 0.25, 0.09).asDiagonal())
           : Eigen::Matrix3d(Eigen::Vector3d(0.01, 0.01, 0.001).asDiagonal());
  if (!amcl.set_initial_pose(d.odom.front(), cov).ok()) {
    state.SkipWithError("set_initial_pose failed");
    return;
  }
  std::size_t i = 0;
  std::size_t excluded = 0;
  core::Pose2 fake_odom{};
  core::Pose2 odom_offset{};  // the loop restarts: keep odometry continuous
  for (auto _ : state) {
    const std::size_t k = i % d.scans.size();
    if (k == 0 && i > 0) {
      odom_offset = core::compose(odom_offset, core::relative(d.odom.front(), d.odom.back()));
    }
    fake_odom = core::compose(fake_odom, core::Pose2{0.3, 0.0, 0.01});
    const core::Pose2 odom = lost ? fake_odom : core::compose(odom_offset, d.odom[k]);
    const UpdateResult r = amcl.update(odom, d.scans[k], d.fleet[k]);
    excluded += amcl.health().beams_excluded_fleet;
    ++i;
    benchmark::DoNotOptimize(r);
    if (!r.updated()) {
      state.SkipWithError("update did not run");
      return;
    }
  }
  state.counters["particles"] = amcl.estimate().particle_count;
  state.counters["clusters"] = amcl.estimate().cluster_count;
  state.counters["beams_excluded_fleet"] =
      static_cast<double>(excluded) / static_cast<double>(std::max<std::size_t>(i, 1));
  state.counters["beam_evals_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * n * kBeams, benchmark::Counter::kIsRate);
}

void BM_AmclUpdate(benchmark::State& state) {  // NOLINT(readability-identifier-naming)
  run_update(state, "likelihood_field", false);
}
void BM_AmclUpdateProb(benchmark::State& state) {  // NOLINT(readability-identifier-naming)
  run_update(state, "likelihood_field_prob", false);
}
void BM_AmclUpdateLost(benchmark::State& state) {  // NOLINT(readability-identifier-naming)
  run_update(state, "likelihood_field", true);
}

void BM_AmclUpdateFleet(benchmark::State& state) {  // NOLINT(readability-identifier-naming)
  run_update(state, "likelihood_field", false, FleetKind::in_view);
}
void BM_AmclUpdateFleetNoHit(benchmark::State& state) {  // NOLINT(readability-identifier-naming)
  run_update(state, "likelihood_field", false, FleetKind::out_of_reach);
}
void BM_AmclUpdateProbFleet(benchmark::State& state) {  // NOLINT(readability-identifier-naming)
  run_update(state, "likelihood_field_prob", false, FleetKind::in_view);
}

void BM_LikelihoodField(benchmark::State& state) {  // NOLINT(readability-identifier-naming)
  const auto n = static_cast<std::size_t>(state.range(0));
  LikelihoodFieldModel model(world().map, {});
  const LaserScan& scan = drive().scans.front();
  BeamSelection selection(kBeams);
  selection.select(scan, {scan.range_min, scan.range_max}, false);
  std::vector<Particle> particles(n);
  Rng rng(9);
  for (Particle& p : particles) {
    p.pose = {world().route.front().x + rng.gaussian(0.5),
              world().route.front().y + rng.gaussian(0.5), rng.gaussian(0.3)};
    p.weight = 1.0 / static_cast<double>(n);
  }
  for (auto _ : state) {
    for (Particle& p : particles) {
      p.weight = 1.0;
    }
    benchmark::DoNotOptimize(model.weigh(particles, selection.beams(), scan.range_max));
  }
  state.counters["beam_evals_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * static_cast<double>(n) * kBeams,
                         benchmark::Counter::kIsRate);
}

void BM_CastScan(benchmark::State& state) {  // NOLINT(readability-identifier-naming)
  LaserScan scan = testing::make_scan_template();
  std::size_t i = 0;
  for (auto _ : state) {
    cast_scan(world().map, world().route[i++ % world().route.size()], 360, scan);
    benchmark::DoNotOptimize(scan.ranges.data());
  }
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()) * 360.0,
                                                    benchmark::Counter::kIsRate);
}

BENCHMARK(BM_AmclUpdate)->Arg(500)->Arg(2000)->Arg(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AmclUpdateProb)->Arg(500)->Arg(2000)->Arg(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AmclUpdateLost)->Arg(2000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AmclUpdateFleet)->Arg(2000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AmclUpdateProbFleet)->Arg(2000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AmclUpdateFleetNoHit)->Arg(2000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_LikelihoodField)->Arg(2000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CastScan)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace amr::localization

BENCHMARK_MAIN();
