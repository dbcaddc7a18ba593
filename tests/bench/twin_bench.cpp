// Google Benchmark: the digital twin with config/wetexplorer.yaml and the
// outdoor profile on the demo site.
//   BM_LockstepLoop7m: 60 s of the loop7m route in lockstep, every sensor
//     drained, no camera polled. Counter realtime_factor (target >= 500).
//   BM_Render*: one 640 x 400 RGB-D frame of each camera at the staging pose
//     of ring R1, noise on. items_per_second is frames/s (target >= 30).
// Run from the source tree: build/bench/twin_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <chrono>

#include "robot/sim/route_runner.hpp"
#include "robot/sim/twin.hpp"
#include "tests/bench/bench_setup.hpp"

namespace {

using we::bench::setup;

void BM_LockstepLoop7m(benchmark::State& state) {
  const auto& s = setup();
  const we::kinematics::TrackedKinematics kinematics(s.cfg.robot.kinematics);
  const auto route = we::sim::scripted_route("loop7m", s.site.start_pose);
  double sim_s = 0.0, wall_s = 0.0;
  for (auto _ : state) {
    we::sim::Twin twin(s.cfg.twin, s.cfg.robot.kinematics, s.site.start_pose, s.site);
    const auto t0 = std::chrono::steady_clock::now();
    const auto stats = we::sim::run_route(twin, kinematics, route, 60.0, {});
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    sim_s += stats.sim_seconds;
    benchmark::DoNotOptimize(twin.ground_truth().distance_m);
  }
  state.counters["realtime_factor"] = sim_s / wall_s;
}
BENCHMARK(BM_LockstepLoop7m)->Unit(benchmark::kMillisecond);

void render(benchmark::State& state, const char* camera_name) {
  const auto& s = setup();
  we::sim::Twin twin(s.cfg.twin, s.cfg.robot.kinematics, we::bench::staging_pose(), s.site);
  we::hal::RgbdCamera* camera = nullptr;
  for (auto* c : twin.cameras()) {
    if (c->name() == camera_name) camera = c;
  }
  if (camera == nullptr) {
    state.SkipWithError("camera not in config");
    return;
  }
  camera->capture();  // builds the scene once
  for (auto _ : state) {
    auto frame = camera->capture();
    benchmark::DoNotOptimize(frame->depth_m.data());
  }
  state.SetItemsProcessed(state.iterations());
}
void BM_RenderTarget(benchmark::State& state) { render(state, "target"); }
void BM_RenderTerrain(benchmark::State& state) { render(state, "terrain"); }
BENCHMARK(BM_RenderTarget)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RenderTerrain)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
