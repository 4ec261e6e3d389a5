// Planner speed: A* across a 2000 x 2000 costmap (plain and lane-aware) and one DWA cycle
// (20 x 20 samples, 1.7 s horizon, all critics, 200 x 200 window). Baselines measured in the
// same run: BM_GridSweep (one pass reading every cell, the floor of any full-grid work) and
// BM_Bfs (uninformed 8-connected breadth-first flood of the same grid).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "amr/core/cost_values.hpp"
#include "amr/core/lane_rule.hpp"
#include "amr/planning/dwa_planner.hpp"
#include "amr/planning/global_planner.hpp"

namespace {

using amr::core::Cell;
using amr::core::Grid;
using amr::core::GridGeometry;

GridGeometry geometry(int size, double res) {
  GridGeometry g;
  g.width = size;
  g.height = size;
  g.resolution_m = res;
  return g;
}

/// Random boxes with a graded ring of `ring` cells (inscribed next to the box, then falling).
Grid<std::uint8_t> obstacle_map(int size, double res, int boxes, int ring, unsigned seed) {
  Grid<std::uint8_t> grid(geometry(size, res), amr::core::kFreeCost);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> pos(size / 20, size - size / 20);
  std::uniform_int_distribution<int> extent(size / 100 + 1, size / 25 + 2);
  for (int b = 0; b < boxes; ++b) {
    const int x0 = pos(rng);
    const int y0 = pos(rng);
    const int w = extent(rng);
    const int h = extent(rng);
    for (int y = std::max(0, y0 - ring); y < std::min(size, y0 + h + ring); ++y) {
      for (int x = std::max(0, x0 - ring); x < std::min(size, x0 + w + ring); ++x) {
        const int dx = std::max({x0 - x, 0, x - (x0 + w - 1)});
        const int dy = std::max({y0 - y, 0, y - (y0 + h - 1)});
        const int d = std::max(dx, dy);
        std::uint8_t cost = amr::core::kLethalCost;
        if (d > 0) {
          cost = d <= ring / 3 ? amr::core::kInscribedCost
                               : static_cast<std::uint8_t>(252 * (ring - d) / ring);
        }
        auto& cell = grid.at({x, y});
        cell = std::max(cell, cost);
      }
    }
  }
  return grid;
}

struct AStarFixture {
  Grid<std::uint8_t> costs = obstacle_map(2000, 0.05, 400, 12, 7);
  Grid<std::uint16_t> lanes{costs.geometry(), amr::core::kNoLane};
  AStarFixture() {
    // One-way aisles every 10 m, 2 m wide: horizontal ones alternately east- and westbound,
    // vertical ones alternately north- and southbound (a warehouse layout).
    for (int y = 0; y < lanes.height(); ++y) {
      for (int x = 0; x < lanes.width(); ++x) {
        if (y % 200 < 40) {
          lanes.at({x, y}) = (y / 200) % 2 == 0 ? 0 : 18000;
        } else if (x % 200 < 40) {
          lanes.at({x, y}) = (x / 200) % 2 == 0 ? 9000 : 27000;
        }
      }
    }
    for (const Cell c : {Cell{20, 20}, Cell{1980, 1980}}) {
      for (int dy = -5; dy <= 5; ++dy) {
        for (int dx = -5; dx <= 5; ++dx) {
          costs.at({c.x + dx, c.y + dy}) = amr::core::kFreeCost;
        }
      }
    }
  }
};

const AStarFixture& astar_fixture() {
  static const AStarFixture kFixture;
  return kFixture;
}

void run_astar(benchmark::State& state, bool lane_aware) {
  const AStarFixture& f = astar_fixture();
  amr::planning::GlobalPlannerParams params;
  params.lane_aware = lane_aware;
  amr::planning::GlobalPlanner planner(params);
  amr::planning::GlobalPlan plan;
  amr::planning::PlanRequest request;
  request.start = {1.0, 1.0, 0.0};
  request.goal = {99.0, 99.0, 0.0};
  request.costs = &f.costs;
  request.lanes = lane_aware ? &f.lanes : nullptr;
  if (planner.plan(request, plan) != amr::planning::PlanStatus::ok) {
    state.SkipWithError("no path in the benchmark map");
    return;
  }
  for (auto _ : state) {
    const auto status = planner.plan(request, plan);
    benchmark::DoNotOptimize(status);
  }
  state.counters["expanded"] = static_cast<double>(plan.expanded);
  state.counters["path_poses"] = static_cast<double>(plan.poses.size());
}

void bm_astar(benchmark::State& state) {
  run_astar(state, false);
}

void bm_astar_lane_aware(benchmark::State& state) {
  run_astar(state, true);
}

void bm_bfs(benchmark::State& state) {
  const AStarFixture& f = astar_fixture();
  const int w = f.costs.width();
  const int h = f.costs.height();
  std::vector<std::uint32_t> queue(f.costs.size());
  std::vector<std::uint8_t> seen(f.costs.size());
  for (auto _ : state) {
    std::fill(seen.begin(), seen.end(), std::uint8_t{0});
    std::size_t head = 0;
    std::size_t tail = 0;
    queue[tail++] = static_cast<std::uint32_t>(20 * w + 20);
    seen[queue[0]] = 1;
    while (head < tail) {
      const std::uint32_t c = queue[head++];
      const int x = static_cast<int>(c % static_cast<std::uint32_t>(w));
      const int y = static_cast<int>(c / static_cast<std::uint32_t>(w));
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx;
          const int ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= w || ny >= h) {
            continue;
          }
          const auto n = static_cast<std::uint32_t>(ny * w + nx);
          if (seen[n] == 0 && f.costs[n] < amr::core::kInscribedCost) {
            seen[n] = 1;
            queue[tail++] = n;
          }
        }
      }
    }
    benchmark::DoNotOptimize(tail);
  }
}

void bm_grid_sweep(benchmark::State& state) {
  const AStarFixture& f = astar_fixture();
  for (auto _ : state) {
    std::uint8_t worst = 0;
    for (std::size_t i = 0; i < f.costs.size(); ++i) {
      worst = std::max(worst, f.costs[i]);
    }
    benchmark::DoNotOptimize(worst);
  }
}

struct DwaFixture {
  Grid<std::uint8_t> costs = obstacle_map(200, 0.05, 6, 12, 3);
  std::vector<amr::core::Pose2> path;
  DwaFixture() {
    for (int x = 0; x < 200; ++x) {
      for (int y = 90; y < 110; ++y) {
        costs.at({x, y}) = std::min<std::uint8_t>(costs.at({x, y}), 40);
      }
    }
    for (int i = 0; i <= 180; ++i) {
      path.push_back({0.5 + 0.05 * i, 5.0, 0.0});
    }
  }
};

void bm_dwa_cycle(benchmark::State& state) {
  static const DwaFixture kF;
  const DwaFixture& f = kF;
  amr::config::DwaConfig params;  // defaults: 20 x 20 samples, sim_time 1.7 s, all critics on
  amr::planning::DwaPlanner planner(params, 0.3);
  const amr::planning::DwaInput input{{2.0, 5.0, 0.1}, {0.3, 0.1}, &f.costs, f.path};
  if (planner.compute(input).status != amr::planning::DwaStatus::ok) {
    state.SkipWithError("DWA found no trajectory in the benchmark window");
    return;
  }
  std::size_t evaluated = 0;
  for (auto _ : state) {
    const auto result = planner.compute(input);
    evaluated = result.evaluated;
    benchmark::DoNotOptimize(result.cmd);
  }
  state.counters["trajectories"] = static_cast<double>(evaluated);
}

void bm_dwa_window_sweep(benchmark::State& state) {
  static const DwaFixture kF;
  const DwaFixture& f = kF;
  for (auto _ : state) {
    std::uint8_t worst = 0;
    for (std::size_t i = 0; i < f.costs.size(); ++i) {
      worst = std::max(worst, f.costs[i]);
    }
    benchmark::DoNotOptimize(worst);
  }
}

}  // namespace

// Registered by name so the benchmark names follow the project's BM_ contract while the
// functions follow the naming rules.
int main(int argc, char** argv) {
  benchmark::RegisterBenchmark("BM_AStar", bm_astar)->Arg(2000)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_AStarLaneAware", bm_astar_lane_aware)
      ->Arg(2000)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_Bfs", bm_bfs)->Arg(2000)->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_GridSweep", bm_grid_sweep)
      ->Arg(2000)
      ->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("BM_DwaCycle", bm_dwa_cycle)->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("BM_DwaWindowSweep", bm_dwa_window_sweep)
      ->Unit(benchmark::kMicrosecond);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) {
    return 1;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
