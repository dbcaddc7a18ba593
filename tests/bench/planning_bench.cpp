// Google Benchmark: costmap inflation and Hybrid-A* on the two maps of
// `wetexplorer bench planning` (the paper's 5 m grid and a 100 m x 100 m,
// 5 cm wetland). Run: build/bench/planning_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include "robot/config/robot_config.hpp"
#include "robot/planning/hybrid_a_star.hpp"
#include "robot/planning/planning_benchmark.hpp"
#include "robot/planning/smoother.hpp"
#include "robot/sim/site_generator.hpp"

namespace {

using namespace we;

const mapping::Costmap& wetland() {
  static const auto map = mapping::Costmap::from_site(sim::generate_wetland_site({}), {}, {});
  return map;
}

const mapping::Costmap& grid() {
  static const auto map =
      mapping::Costmap::from_site(config::load_site_file("config/sites/demo.yaml"), {}, {});
  return map;
}

void BM_InflateWetland2000x2000(benchmark::State& state) {
  auto map = wetland();
  for (auto _ : state) {
    map.inflate();
    benchmark::DoNotOptimize(map.costs().data());
  }
  state.counters["cells"] = map.width() * map.height();
}
BENCHMARK(BM_InflateWetland2000x2000)->Unit(benchmark::kMillisecond);

void plan_pairs(benchmark::State& state, const mapping::Costmap& map, double min_distance) {
  planning::HybridAStar planner(map, {});
  const auto pairs = planning::sample_pairs(planner.checker(), 50, min_distance, 1);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& [a, b] = pairs[i++ % pairs.size()];
    auto r = planner.plan(a, b);
    if (r.ok()) r.path = planning::smooth(r.path, planner.checker(), 0.2);
    benchmark::DoNotOptimize(r.path.data());
  }
}

void BM_HybridAStarGrid5m(benchmark::State& state) { plan_pairs(state, grid(), 1.5); }
BENCHMARK(BM_HybridAStarGrid5m)->Unit(benchmark::kMillisecond);

void BM_HybridAStarWetland100m(benchmark::State& state) { plan_pairs(state, wetland(), 3.0); }
BENCHMARK(BM_HybridAStarWetland100m)->Unit(benchmark::kMillisecond)->Iterations(50);

}  // namespace

BENCHMARK_MAIN();
