// Costmap speed (Google Benchmark, --benchmark_format=json). Every figure that has a target
// carries its baseline measured in the same run as a counter:
//   BM_Compose/N: the seven-layer master composition of an N x N window against a memcpy
//   touching as many bytes (7 layer reads + 1 master write = 8 N^2 bytes: memcpy of 4 N^2),
//   as wall-clock and as thread-CPU ratios.
//   BM_WindowMoveInflation/N: a rolling N x N window moving one cell per update over a map
//   with 5% lethal cells, incremental inflation against full re-inflation of the window (two
//   identical costmaps, alternated in the same loop): ratio_full_vs_incremental.
#include <benchmark/benchmark.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <vector>

#include "amr/config/costmap_config.hpp"
#include "amr/costmap/costmap_builder.hpp"

namespace amr::costmap {
namespace {

core::Nanoseconds ms(long long v) {
  return std::chrono::milliseconds(v);
}

/// CPU time of this thread [s]: robust against other processes preempting the benchmark.
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

core::Grid<std::uint8_t> lethal_map(const core::GridGeometry& g, double fraction,
                                    std::uint32_t seed) {
  core::Grid<std::uint8_t> map(g, 0);
  const auto limit = static_cast<std::uint32_t>(fraction * 4294967295.0);
  for (std::size_t i = 0; i < map.size(); ++i) {
    seed = seed * 1664525U + 1013904223U;
    map[i] = seed < limit ? core::kLethalCost : 0;
  }
  return map;
}

/// All seven layers with inputs over an n x n map (5 cm cells).
BuiltCostmap seven_layer_costmap(int n) {
  const core::GridGeometry g{n, n, 0.05, {}};
  auto built = build_costmap(config::CostmapConfig{}, g, false, "me");
  const LayerHandles& h = built.layers;
  const auto map = lethal_map(g, 0.05, 1);
  (void)h.static_layer->set_map(map, ms(1));
  (void)h.prohibition->set_mask(lethal_map(g, 0.01, 2), ms(1));
  core::Grid<std::uint16_t> lanes(g, core::kNoLane);
  for (std::size_t i = 0; i < lanes.size(); i += 3) {
    lanes[i] = static_cast<std::uint16_t>(i % 36000);
  }
  (void)h.lane->set_lanes(lanes, ms(1));
  const double size_m = n * 0.05;
  const std::vector<core::Vec2> pts{
      {0.2 * size_m, 0.2 * size_m}, {0.4 * size_m, 0.2 * size_m}, {0.4 * size_m, 0.3 * size_m}};
  (void)h.region->set_regions({{"r", core::ConvexPolygon::from_points(pts).value(), 0.2, {}}},
                              ms(1));
  for (int k = 0; k < 5; ++k) {
    (void)h.fleet->set_robot_pose({RobotId::from(std::string("r") + std::to_string(k)),
                                   {size_m * (0.1 + 0.15 * k), size_m * 0.5, 0.0},
                                   0.3,
                                   ms(1)});
  }
  LaserScan scan;
  scan.sensor_pose = {size_m * 0.5, size_m * 0.5, 0.0};
  for (int i = 0; i < 360; ++i) {
    scan.ranges_m.push_back(2.0F);
    scan.angles_rad.push_back(static_cast<float>(i) * 0.01745F);
  }
  (void)h.obstacle->set_scan(scan);
  (void)built.costmap->set_robot_pose({size_m * 0.5, size_m * 0.5, 0.0}, 0.3, ms(1));
  built.costmap->update(ms(2));
  return built;
}

void bm_compose(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  auto built = seven_layer_costmap(n);
  LayeredCostmap& m = *built.costmap;
  const std::size_t cells = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
  std::vector<std::uint8_t> src(4 * cells, 1);
  std::vector<std::uint8_t> dst(4 * cells, 0);
  double compose_s = 0.0;
  double memcpy_s = 0.0;
  double compose_cpu_s = 0.0;
  double memcpy_cpu_s = 0.0;
  long long k = 3;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_s();
    m.invalidate_master();
    benchmark::DoNotOptimize(m.update(ms(k++)));
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = thread_cpu_s();
    std::memcpy(dst.data(), src.data(), src.size());
    benchmark::DoNotOptimize(dst.data());
    benchmark::ClobberMemory();
    const auto t2 = std::chrono::steady_clock::now();
    const double c2 = thread_cpu_s();
    const double c = std::chrono::duration<double>(t1 - t0).count();
    compose_s += c;
    memcpy_s += std::chrono::duration<double>(t2 - t1).count();
    compose_cpu_s += c1 - c0;
    memcpy_cpu_s += c2 - c1;
    state.SetIterationTime(c);
  }
  const auto iters = static_cast<double>(state.iterations());
  state.counters["layers"] = static_cast<double>(m.layers().size());
  state.counters["memcpy_floor_us"] = memcpy_s / iters * 1e6;
  state.counters["compose_us"] = compose_s / iters * 1e6;
  state.counters["compose_cpu_us"] = compose_cpu_s / iters * 1e6;
  state.counters["memcpy_cpu_us"] = memcpy_cpu_s / iters * 1e6;
  // Wall-clock ratio (meaningful on an idle machine) and thread-CPU ratio (robust when
  // other processes share the cores).
  state.counters["ratio_vs_memcpy"] = compose_s / memcpy_s;
  state.counters["cpu_ratio_vs_memcpy"] = compose_cpu_s / memcpy_cpu_s;
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(8 * cells));
}
BENCHMARK(bm_compose)
    ->Name("BM_Compose")
    ->Arg(200)
    ->Arg(2000)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);

/// A site with 100 robots: every /multi_robot update moves every robot; 5 of them are inside
/// the robot's 10 m local window, 95 outside. Two identical seven-layer 200 x 200 costmaps,
/// one told about the 5 only and one about all 100, updated alternately in the same loop:
/// ratio_100_vs_5 is what the 95 robots outside the window cost the composition; feed_*_us
/// what one /multi_robot sample's set_robot_pose() calls cost the listener.
void bm_compose_fleet(benchmark::State& state) {
  const int n = 200;
  auto five = seven_layer_costmap(n);
  auto hundred = seven_layer_costmap(n);
  const double size_m = n * 0.05;
  std::vector<RobotId> ids;
  for (int r = 0; r < 100; ++r) {
    std::string id = "r";
    id += std::to_string(r);
    ids.push_back(RobotId::from(id));
  }
  const auto feed = [&](BuiltCostmap& b, int robots, long long k) {
    for (int r = 0; r < robots; ++r) {
      const double step = 0.01 * static_cast<double>(k % 50);
      // r < 5: inside the window (as seven_layer_costmap placed them); the rest on a 2 m grid
      // of a 20 x 20 m site beyond it.
      const core::Pose2 p =
          r < 5 ? core::Pose2{size_m * (0.1 + 0.15 * r) + step, size_m * 0.5, 0.0}
                : core::Pose2{size_m + 2.0 + 2.0 * (r % 10) + step, 2.0 * (r / 10), 0.0};
      (void)b.layers.fleet->set_robot_pose({ids[static_cast<std::size_t>(r)], p, 0.3, ms(k)});
    }
  };
  double five_s = 0.0;
  double hundred_s = 0.0;
  double feed_five_s = 0.0;
  double feed_hundred_s = 0.0;
  long long k = 3;
  for (auto _ : state) {
    const auto f0 = std::chrono::steady_clock::now();
    feed(five, 5, k);
    const auto f1 = std::chrono::steady_clock::now();
    feed(hundred, 100, k);
    const auto f2 = std::chrono::steady_clock::now();
    feed_five_s += std::chrono::duration<double>(f1 - f0).count();
    feed_hundred_s += std::chrono::duration<double>(f2 - f1).count();
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(five.costmap->update(ms(k)));
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(hundred.costmap->update(ms(k)));
    const auto t2 = std::chrono::steady_clock::now();
    ++k;
    five_s += std::chrono::duration<double>(t1 - t0).count();
    hundred_s += std::chrono::duration<double>(t2 - t1).count();
    state.SetIterationTime(std::chrono::duration<double>(t2 - t1).count());
  }
  const auto iters = static_cast<double>(state.iterations());
  state.counters["fleet_5_us"] = five_s / iters * 1e6;
  state.counters["fleet_100_us"] = hundred_s / iters * 1e6;
  state.counters["ratio_100_vs_5"] = hundred_s / five_s;
  // The input side: set_robot_pose() for every robot of one /multi_robot sample.
  state.counters["feed_5_us"] = feed_five_s / iters * 1e6;
  state.counters["feed_100_us"] = feed_hundred_s / iters * 1e6;
}
BENCHMARK(bm_compose_fleet)
    ->Name("BM_ComposeFleet")
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);

/// Full inflation of an n x n map with 5% lethal cells (the layer alone).
void bm_inflation(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const core::GridGeometry g{n, n, 0.05, {}};
  LayeredCostmap m({g, false, "me"});
  auto& st = m.add_layer<StaticLayer>(true);
  auto& inf = m.add_layer<InflationLayer>(0.55, 3.0, 0.3);
  inf.set_full_recompute(true);  // otherwise unchanged sources would be skipped
  (void)st.set_map(lethal_map(g, 0.05, 3), ms(1));
  m.update(ms(1));
  Layer* below[] = {&st};
  UpdateContext ctx;
  ctx.window = g;
  ctx.below = below;
  for (auto _ : state) {
    CellWindow bounds = CellWindow::full(n, n);
    inf.update_bounds(ctx, bounds);
    inf.update_costs(ctx, bounds);
    benchmark::DoNotOptimize(inf.costs().storage().data());
  }
  state.counters["cells"] = static_cast<double>(g.cell_count());
}
BENCHMARK(bm_inflation)->Name("BM_Inflation")->Arg(2000)->Unit(benchmark::kMillisecond);

/// One robot seen by the lidar moves 5 cm: obstacle marking + incremental re-inflation +
/// composition of the changed window, on an n x n map with 5% lethal cells.
void bm_inflation_incremental(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const core::GridGeometry g{n, n, 0.05, {}};
  config::CostmapConfig cfg;
  cfg.layers = {"static", "obstacle", "inflation"};
  auto built = build_costmap(cfg, g, false, "me");
  (void)built.layers.static_layer->set_map(lethal_map(g, 0.05, 4), ms(1));
  built.costmap->update(ms(1));
  const double c = n * 0.05 * 0.5;
  LaserScan scan;
  scan.sensor_pose = {c, c, 0.0};
  for (int i = -8; i <= 8; ++i) {
    scan.ranges_m.push_back(1.5F);
    scan.angles_rad.push_back(static_cast<float>(i) * 0.02F);
  }
  long long k = 2;
  std::size_t cells = 0;
  for (auto _ : state) {
    state.PauseTiming();
    scan.sensor_pose.y = c + 0.05 * static_cast<double>(k % 2);  // the robot ahead moves
    (void)built.layers.obstacle->set_scan(scan);
    state.ResumeTiming();
    benchmark::DoNotOptimize(built.costmap->update(ms(k++)));
    cells = built.costmap->last_window().cell_count();
  }
  state.counters["window_cells"] = static_cast<double>(cells);
}
BENCHMARK(bm_inflation_incremental)
    ->Name("BM_InflationIncremental")
    ->Arg(2000)
    ->Unit(benchmark::kMicrosecond);

/// The rolling window moves one cell per update (around a square, so every direction and the
/// diagonals occur); static + obstacle + inflation over a 2000 x 2000 map with 5% lethal
/// cells. The same moves drive a costmap whose inflation re-inflates the whole window.
void bm_window_move_inflation(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const core::GridGeometry map_g{2000, 2000, 0.05, {}};
  const auto map = lethal_map(map_g, 0.05, 6);
  config::CostmapConfig cfg;
  cfg.layers = {"static", "obstacle", "inflation"};
  cfg.local_width_m = n * 0.05;
  cfg.local_height_m = n * 0.05;
  const auto make = [&](bool full) {
    auto b = build_costmap(cfg, map_g, true, "me");
    b.layers.inflation->set_full_recompute(full);
    (void)b.layers.static_layer->set_map(map, ms(1));
    (void)b.costmap->set_robot_pose({50.0, 50.0, 0.0}, 0.3, ms(1));
    b.costmap->update(ms(1));
    return b;
  };
  auto incremental = make(false);
  auto full = make(true);
  // 8 legs of 10 cells: +x, +x+y, +y, -x+y, -x, -x-y, -y, +x-y (back to the start).
  constexpr std::array<std::array<int, 2>, 8> kLegs{
      {{1, 0}, {1, 1}, {0, 1}, {-1, 1}, {-1, 0}, {-1, -1}, {0, -1}, {1, -1}}};
  double incremental_s = 0.0;
  double full_s = 0.0;
  double incremental_cpu_s = 0.0;
  double full_cpu_s = 0.0;
  double incremental_cells = 0.0;
  core::Vec2 p{50.0, 50.0};
  long long k = 2;
  for (auto _ : state) {
    const auto& leg = kLegs[static_cast<std::size_t>((k / 10) % 8)];
    p.x += 0.05 * leg[0];
    p.y += 0.05 * leg[1];
    (void)incremental.costmap->set_robot_pose({p.x, p.y, 0.0}, 0.3, ms(k));
    (void)full.costmap->set_robot_pose({p.x, p.y, 0.0}, 0.3, ms(k));
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_s();
    benchmark::DoNotOptimize(incremental.costmap->update(ms(k)));
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = thread_cpu_s();
    benchmark::DoNotOptimize(full.costmap->update(ms(k)));
    const auto t2 = std::chrono::steady_clock::now();
    const double c2 = thread_cpu_s();
    const double inc = std::chrono::duration<double>(t1 - t0).count();
    incremental_s += inc;
    full_s += std::chrono::duration<double>(t2 - t1).count();
    incremental_cpu_s += c1 - c0;
    full_cpu_s += c2 - c1;
    incremental_cells += static_cast<double>(incremental.layers.inflation->last_inflated_cells());
    state.SetIterationTime(inc);
    ++k;
  }
  const auto iters = static_cast<double>(state.iterations());
  state.counters["incremental_us"] = incremental_s / iters * 1e6;
  state.counters["full_us"] = full_s / iters * 1e6;
  state.counters["ratio_full_vs_incremental"] = full_s / incremental_s;
  state.counters["cpu_ratio_full_vs_incremental"] = full_cpu_s / incremental_cpu_s;
  state.counters["inflated_cells_incremental"] = incremental_cells / iters;
  state.counters["window_cells"] =
      static_cast<double>(incremental.costmap->geometry().cell_count());
}
BENCHMARK(bm_window_move_inflation)
    ->Name("BM_WindowMoveInflation")
    ->Arg(200)
    ->UseManualTime()
    ->Unit(benchmark::kMicrosecond);

/// Lane filter recompute after a yaw change over an n x n lane mask (the layer alone).
void bm_lane_recompute(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const core::GridGeometry g{n, n, 0.05, {}};
  LayeredCostmap m({g, false, "me"});
  auto& lane = m.add_layer<LaneLayer>(core::LaneRule{}, 0.05);
  core::Grid<std::uint16_t> lanes(g, core::kNoLane);
  std::uint32_t seed = 5;
  for (std::size_t i = 0; i < lanes.size(); ++i) {
    seed = seed * 1664525U + 1013904223U;
    lanes[i] = (seed >> 28) < 12 ? static_cast<std::uint16_t>((seed >> 8) % 36000) : core::kNoLane;
  }
  (void)lane.set_lanes(lanes, ms(1));
  m.update(ms(1));
  UpdateContext ctx;
  ctx.window = g;
  ctx.has_robot = true;
  long long k = 0;
  for (auto _ : state) {
    ctx.robot.pose.yaw = 0.5 * static_cast<double>(k++ % 10);  // always > yaw_step apart
    CellWindow bounds{};
    lane.update_bounds(ctx, bounds);
    lane.update_costs(ctx, bounds);
    benchmark::DoNotOptimize(lane.costs().storage().data());
  }
  state.counters["cells"] = static_cast<double>(g.cell_count());
}
BENCHMARK(bm_lane_recompute)->Name("BM_LaneRecompute")->Arg(2000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace amr::costmap

BENCHMARK_MAIN();
