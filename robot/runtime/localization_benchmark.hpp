#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "robot/runtime/localization_pipeline.hpp"
#include "robot/sim/twin.hpp"

namespace we::runtime {

/// The paper's localization table, in the twin: closed loops of about 7 m at
/// 0.5 m/s, one per seed, every method fed the same sensor streams.
struct LocalizationBenchmarkOptions {
  sim::TwinParams twin;  ///< the outdoor profile
  kinematics::TrackedKinematicsParams kinematics;
  LocalizationParams localization;
  site::Site site;
  std::string route = "loop7m";
  int runs = 3;
  std::uint64_t seed = 1;  ///< run i uses seed + i
  double duration_s = 60.0;
  double warmup_s = 2.0;    ///< errors are counted after this
  double sample_hz = 20.0;  ///< error samples (the output rate)
};

struct LocalizationRow {
  std::string method;      ///< kinematics, odom_imu, odom_imu_gps, gps_raw
  double pos_err_m = 0.0;  ///< mean 3D position error of base_link
  double pos_std_m = 0.0;
  double head_err_deg = 0.0;  ///< mean absolute heading error
  double head_std_deg = 0.0;
  std::size_t samples = 0;
};

struct LocalizationBenchmarkResult {
  std::vector<LocalizationRow> rows;
  double ukf_update_us = 0.0;  ///< mean position-UKF measurement (predict + update)
  double distance_m = 0.0;     ///< driven over all runs
  std::size_t gnss_rejected = 0;
};

/// Ground truth is read here and only here: the filters see the twin's
/// encoders, IMU and UBX bytes through the real decoder.
LocalizationBenchmarkResult run_localization_benchmark(const LocalizationBenchmarkOptions& opt);

}  // namespace we::runtime
