// Google Benchmark: one predict + update of a 15-state UKF (the position
// UKF's size, robot_localization's state) with a 6-D measurement.
// Target for the position UKF: at most 20 us. Run: build/bench/ukf_bench
#include <benchmark/benchmark.h>

#include "robot/localization/ukf.hpp"

namespace {

using State = Eigen::Matrix<double, 15, 1>;
using Cov = Eigen::Matrix<double, 15, 15>;
using Meas = Eigen::Matrix<double, 6, 1>;

void BM_Ukf15PredictUpdate6(benchmark::State& state) {
  we::localization::Ukf<15> ukf({}, State::Zero(), Cov::Identity() * 0.01, {3, 4, 5});
  const Cov Q = Cov::Identity() * 1e-4;
  const Eigen::Matrix<double, 6, 6> R = Eigen::Matrix<double, 6, 6>::Identity() * 1e-4;
  const double dt = 0.05;
  Meas z = Meas::Zero();
  for (auto _ : state) {
    // x, y, z, roll, pitch, yaw, then body velocities and rates: a 3D
    // constant-velocity model rotated by the yaw.
    ukf.predict(
        [dt](const State& x) {
          State y = x;
          const double c = std::cos(x(5)), s = std::sin(x(5));
          y(0) += (c * x(6) - s * x(7)) * dt;
          y(1) += (s * x(6) + c * x(7)) * dt;
          y(2) += x(8) * dt;
          y(3) += x(9) * dt;
          y(4) += x(10) * dt;
          y(5) += x(11) * dt;
          y.segment<3>(6) += x.segment<3>(12) * dt;
          return y;
        },
        Q);
    z(0) += 0.01;
    const auto r = ukf.update<6>([](const State& x) { return Meas(x.head<6>()); }, z, R,
                                 {false, false, false, true, true, true});
    benchmark::DoNotOptimize(r.mahalanobis2);
  }
}
BENCHMARK(BM_Ukf15PredictUpdate6)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
