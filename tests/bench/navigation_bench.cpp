// Google Benchmark: one Regulated Pure Pursuit step (closest point, carrot,
// regulation, the collision look-ahead along the commanded arc on the
// costmap) and one TCP-aligner step, on a Hybrid-A* path across the demo
// site. Target: one RPP step well under 1 ms.
// Run: build/bench/navigation_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include "robot/control/regulated_pure_pursuit.hpp"
#include "robot/control/tcp_aligner.hpp"
#include "robot/planning/hybrid_a_star.hpp"
#include "robot/planning/smoother.hpp"
#include "tests/bench/bench_setup.hpp"

namespace {

using namespace we;

struct Scene {
  mapping::Costmap map;
  planning::Path path;
  Scene()
      : map(mapping::Costmap::from_site(bench::setup().site, bench::setup().cfg.planning.costmap,
                                        bench::setup().cfg.planning.footprint)) {
    planning::HybridAStar planner(map, bench::setup().cfg.planning.hybrid);
    const auto r = planner.plan(geometry::Pose2{-1.5, -1.0, 0.0}, geometry::Pose2{6.0, 6.0, 1.57});
    path = planning::smooth(r.path, planner.checker(), 0.2);
  }
};

const Scene& scene() {
  static const Scene s;
  return s;
}

// Poses along the path, each a little off it (as a tracked robot is).
void rpp_step(benchmark::State& state, bool with_costmap) {
  const auto& s = scene();
  const mapping::FootprintChecker checker(s.map, 72);
  control::RegulatedPurePursuit rpp(bench::setup().cfg.robot.navigation.rpp);
  if (with_costmap) rpp.set_checker(&checker);
  rpp.set_path(s.path);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto& p = s.path[i];
    const auto out = rpp.compute({p.x + 0.02, p.y - 0.01, p.yaw + 0.03}, 1.0 / 30.0);
    benchmark::DoNotOptimize(out.cmd);
    if (++i + 20 >= s.path.size()) {
      i = 0;
      rpp.set_path(s.path);
    }
  }
  state.counters["path_poses"] = static_cast<double>(s.path.size());
}

void BM_RppStepWithCollisionLookahead(benchmark::State& state) { rpp_step(state, true); }
BENCHMARK(BM_RppStepWithCollisionLookahead)->Unit(benchmark::kMicrosecond);

void BM_RppStepWithoutCostmap(benchmark::State& state) { rpp_step(state, false); }
BENCHMARK(BM_RppStepWithoutCostmap)->Unit(benchmark::kMicrosecond);

void BM_TcpAlignerStep(benchmark::State& state) {
  control::TcpAligner aligner(bench::setup().cfg.robot.navigation.aligner);
  aligner.start({1.05, 0.0}, 0.05, 0.0);
  double t = 0.0;
  const auto T = geometry::make_isometry({0.1, 0.01, 0.0}, {0.01, -0.02, 0.02});
  for (auto _ : state) {
    t += 1e-6;  // never times out
    benchmark::DoNotOptimize(aligner.update(T, t).cmd);
  }
}
BENCHMARK(BM_TcpAlignerStep)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
