// Google Benchmark: the digital twin with config/wetexplorer.yaml and the
// outdoor profile on the demo site.
//   BM_LockstepLoop7m: 60 s of the loop7m route in lockstep, every sensor
//     drained, no camera polled. Counter realtime_factor (target >= 500).
//   BM_Render*: one 640 x 400 RGB-D frame of each camera at the staging pose
//     of ring R1, noise on. items_per_second is frames/s (target >= 30).
// Run from the source tree: build/bench/twin_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>

#include "robot/config/robot_config.hpp"
#include "robot/sim/route_runner.hpp"
#include "robot/sim/twin.hpp"

namespace {

struct Setup {
  we::config::RobotConfig cfg;
  we::site::Site site;
};

const Setup& setup() {
  static const Setup s = [] {
    const char* src = std::getenv("WETEXPLORER_SOURCE_DIR");
    const std::filesystem::path root = src ? src : ".";
    const auto file = root / "config/wetexplorer.yaml";
    auto yaml = we::config::load_yaml_file(file);
    yaml["sim"]["profile"] = "outdoor";
    we::config::YamlReader r(file.string());
    Setup out;
    out.cfg = we::config::read_robot_config(yaml, file.parent_path(), r);
    r.throw_if_errors();
    out.site = we::config::load_site_file(out.cfg.site_file);
    return out;
  }();
  return s;
}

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
  // Staging at R1: the chamber 0.45 m short of the ring, facing it.
  const auto& ring = s.site.rings.front();
  const we::geometry::Pose2 staging{ring.p_map.x() - 1.05, ring.p_map.y(), 0.0};
  we::sim::Twin twin(s.cfg.twin, s.cfg.robot.kinematics, staging, s.site);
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
