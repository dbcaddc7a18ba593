// Google Benchmark: one predict + update of a 15-state UKF
// (robot_localization's state) with a 6-D measurement, and of the position
// UKF itself (18 states) with its twist, its twist and accelerometer, and its
// RTK measurements. Target for the position UKF: at most 20 us.
// Run: build/bench/ukf_bench
#include <benchmark/benchmark.h>

#include "robot/localization/position_ukf.hpp"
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

// The position UKF at 250 Hz: predict 4 ms and fuse the velocity UKF's twist.
void BM_PositionUkfTwist(benchmark::State& state) {
  we::localization::PositionUkf ukf({}, we::geometry::Isometry3::Identity());
  const Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Identity() * 1e-4;
  std::int64_t ns = 0;
  for (auto _ : state) {
    ns += 4'000'000;
    ukf.add_twist(we::time::Time(ns), {0.5, 0.0, 0.0}, {0.0, 0.0, 0.3}, cov);
  }
  benchmark::DoNotOptimize(ukf.state());
}
BENCHMARK(BM_PositionUkfTwist)->Unit(benchmark::kMicrosecond);

// As the robot runs it: the twist and the accelerometer sample of the same
// instant (its z axis), one 7-D update.
void BM_PositionUkfTwistAndAccelerometer(benchmark::State& state) {
  we::localization::PositionUkf ukf({}, we::geometry::Isometry3::Identity());
  const Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Identity() * 1e-4;
  const we::geometry::Vec3 f(0.0, 0.15, we::localization::kStandardGravity);
  std::int64_t ns = 0;
  for (auto _ : state) {
    ns += 4'000'000;
    ukf.add_twist(we::time::Time(ns), {0.5, 0.0, 0.0}, {0.0, 0.0, 0.3}, cov, f);
  }
  benchmark::DoNotOptimize(ukf.state());
}
BENCHMARK(BM_PositionUkfTwistAndAccelerometer)->Unit(benchmark::kMicrosecond);

// One RTK epoch: predict, antenna position through the lever arm (3-D) and
// the moving-base heading (1-D).
void BM_PositionUkfRtkEpoch(benchmark::State& state) {
  we::localization::PositionUkf ukf({}, we::geometry::Isometry3::Identity());
  we::localization::GnssFix fix;
  fix.position_valid = true;
  fix.carr_soln = 2;
  fix.h_acc_m = 0.015;
  fix.v_acc_m = 0.025;
  fix.heading_valid = true;
  fix.heading_acc_rad = 0.01;
  fix.p_map_antenna = {-0.30, 0.0, 0.65};
  std::int64_t ns = 0;
  for (auto _ : state) {
    ns += 200'000'000;
    fix.stamp = we::time::Time(ns);
    ukf.add_gnss(fix);
  }
  benchmark::DoNotOptimize(ukf.state());
}
BENCHMARK(BM_PositionUkfRtkEpoch)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
