// Google Benchmark: ring perception on frames the twin renders with
// config/wetexplorer.yaml and the outdoor profile, at the staging pose of
// the demo site's first ring (robot turned by a seeded +-8 deg, 10 frames).
//   BM_ClassicalDetector: the classical detector alone. items_per_second is
//     frames/s (target >= 15 on one core).
//   BM_RingPose/<method>: the whole pipeline per frame: detection, masked
//     depth, centroid guess, registration, overlap (target for global_icp:
//     median <= 40 ms). `wetexplorer bench registration` is the accuracy table.
// Run from the source tree: build/bench/perception_bench --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <random>

#include "robot/perception/ring_pose_estimator.hpp"
#include "robot/sim/twin.hpp"
#include "tests/bench/bench_setup.hpp"

namespace {

struct Shot {
  we::hal::RgbdFrame frame;
  we::geometry::Vec3 up_camera;
};

const std::vector<Shot>& shots() {
  static const std::vector<Shot> out = [] {
    const auto& s = we::bench::setup();
    std::vector<Shot> v;
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < 10; ++i) {
      auto twin_params = s.cfg.twin;
      twin_params.seed = 1000 + static_cast<std::uint64_t>(i);
      auto pose = we::bench::staging_pose();
      pose.yaw += 0.14 * u(rng);
      we::sim::Twin twin(twin_params, s.cfg.robot.kinematics, pose, s.site);
      for (auto* c : twin.cameras()) {
        if (c->name() != "target") continue;
        const auto T_map_camera =
            twin.ground_truth().T_map_base_3d() * twin_params.cameras.front().T_base_camera;
        v.push_back(
            {*c->capture(), T_map_camera.linear().transpose() * we::geometry::Vec3::UnitZ()});
      }
    }
    return v;
  }();
  return out;
}

void BM_ClassicalDetector(benchmark::State& state) {
  const auto& frames = shots();
  if (frames.empty()) {
    state.SkipWithError("no target camera in config");
    return;
  }
  const we::perception::ClassicalRingDetector detector;
  std::size_t i = 0, found = 0;
  for (auto _ : state) {
    const auto d = detector.detect(frames[i++ % frames.size()].frame);
    found += d ? 1 : 0;
    benchmark::DoNotOptimize(d);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["found"] = static_cast<double>(found) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_ClassicalDetector)->Unit(benchmark::kMillisecond);

void BM_RingPose(benchmark::State& state) {
  const auto& frames = shots();
  if (frames.empty()) {
    state.SkipWithError("no target camera in config");
    return;
  }
  const auto method = static_cast<we::perception::RegistrationMethod>(state.range(0));
  state.SetLabel(std::string(we::perception::to_string(method)));
  static const we::perception::RingPoseEstimator estimator;
  std::size_t i = 0, registered = 0;
  for (auto _ : state) {
    const auto& shot = frames[i++ % frames.size()];
    const auto r = estimator.estimate(shot.frame, method, shot.up_camera);
    registered += r.registered ? 1 : 0;
  }
  state.counters["registered"] =
      static_cast<double>(registered) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_RingPose)
    ->Arg(static_cast<int>(we::perception::RegistrationMethod::kIcp))
    ->Arg(static_cast<int>(we::perception::RegistrationMethod::kGlobal))
    ->Arg(static_cast<int>(we::perception::RegistrationMethod::kGlobalIcp))
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
