// AMCL update cost: motion model + sensor model + KLD/low-variance resampling + clustering,
// for 500 / 2000 / 10000 particles and 60 beams. Target: 2000 x 60 under 1 ms.
//
// BM_AmclUpdate/N      one full update() while tracking (nav2's default likelihood_field)
// BM_AmclUpdateProb/N  the same with likelihood_field_prob (what robot.yaml ships)
// BM_AmclUpdateLost/N  a filter that never converges: a wide cloud and odometry that does not
//                      match the scans (the worst case for KLD binning and clustering)
// BM_LikelihoodField/N  the sensor model alone, the baseline the update is compared with
// BM_CastScan           the simulator lidar: one 360-beam scan on the test map
// Counter beam_evals_per_s = particles x beams per second of wall time.
// The particle count is held at N (min_particles = max_particles = N).

#include <benchmark/benchmark.h>

#include <cmath>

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
};

const Drive& drive() {
  static const Drive kDrive = [] {
    Drive out;
    testing::Lidar lidar(world().map, 5);
    const auto& route = world().route;
    for (std::size_t i = 0; i + 6 < route.size(); i += 6) {
      LaserScan s = testing::make_scan_template();
      lidar.measure(route[i], s);
      out.scans.push_back(std::move(s));
      out.odom.push_back(route[i]);
    }
    return out;
  }();
  return kDrive;
}

/// `spread`: start from a 0.5 m / 0.3 rad cloud and feed odometry that does not match the
/// scans, so the filter never converges (the worst case: many bins and clusters).
void run_update(benchmark::State& state, const char* model, bool lost) {
  const auto n = static_cast<int>(state.range(0));
  config::AmclConfig c;
  c.min_particles = n;  // hold the count at N
  c.max_particles = n;
  c.max_beams = kBeams;
  c.laser_model_type = model;
  Amcl amcl(c, world().map, 3);
  const Drive& d = drive();
  const Eigen::Matrix3d cov =
      lost ? Eigen::Matrix3d(Eigen::Vector3d(0.25, 0.25, 0.09).asDiagonal())
           : Eigen::Matrix3d(Eigen::Vector3d(0.01, 0.01, 0.001).asDiagonal());
  if (!amcl.set_initial_pose(d.odom.front(), cov).ok()) {
    state.SkipWithError("set_initial_pose failed");
    return;
  }
  std::size_t i = 0;
  core::Pose2 fake_odom{};
  core::Pose2 odom_offset{};  // the loop restarts: keep odometry continuous
  for (auto _ : state) {
    const std::size_t k = i % d.scans.size();
    if (k == 0 && i > 0) {
      odom_offset = core::compose(odom_offset, core::relative(d.odom.front(), d.odom.back()));
    }
    fake_odom = core::compose(fake_odom, core::Pose2{0.3, 0.0, 0.01});
    const core::Pose2 odom = lost ? fake_odom : core::compose(odom_offset, d.odom[k]);
    const UpdateResult r = amcl.update(odom, d.scans[k]);
    ++i;
    benchmark::DoNotOptimize(r);
    if (!r.updated()) {
      state.SkipWithError("update did not run");
      return;
    }
  }
  state.counters["particles"] = amcl.estimate().particle_count;
  state.counters["clusters"] = amcl.estimate().cluster_count;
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
BENCHMARK(BM_LikelihoodField)->Arg(2000)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_CastScan)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace amr::localization

BENCHMARK_MAIN();
