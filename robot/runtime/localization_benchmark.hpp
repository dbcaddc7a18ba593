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
  /// NEES samples are taken this far apart, so that they are about
  /// independent (the estimate's error is correlated over seconds) and the
  /// chi-square bounds of their mean hold [s].
  double nees_interval_s = 5.0;
};

struct LocalizationRow {
  std::string method;      ///< kinematics, odom_imu, odom_imu_gps, gps_raw
  double pos_err_m = 0.0;  ///< mean 3D position error of base_link
  double pos_std_m = 0.0;
  double head_err_deg = 0.0;  ///< mean absolute heading error
  double head_std_deg = 0.0;
  std::size_t samples = 0;
  /// Mean 3D distance of where the method puts the main antenna (its
  /// base_link through the configured lever arm) from the RTK reading, at
  /// the RTK-fixed epochs: the paper's reference was the receiver. NaN for
  /// gps_raw, which is that reading, or when no epoch was fixed.
  double pos_err_vs_rtk_m = 0.0;
};

/// Share of the receiver's epochs by what it reported (a wrong fix counts
/// as fixed: the robot cannot tell).
struct RtkTimeFraction {
  double fixed = 0.0, rtk_float = 0.0, none = 0.0;
  std::size_t epochs = 0;
};

/// The position UKF's consistency: the mean normalised estimation error
/// squared of its position (3 dof) against the truth, with the 95 % bounds
/// of that mean for `samples` independent draws (chi-square / samples).
struct NeesSummary {
  double mean = 0.0;
  int dof = 3;
  double lower = 0.0, upper = 0.0;
  std::size_t samples = 0;
};

struct LocalizationBenchmarkResult {
  std::vector<LocalizationRow> rows;
  double ukf_update_us = 0.0;  ///< mean position-UKF measurement (predict + update)
  double distance_m = 0.0;     ///< driven over all runs
  std::size_t gnss_rejected = 0;
  /// Mean angle between the true up and the fused estimate's (its roll and
  /// pitch from the robot's own attitude filter) [deg].
  double tilt_err_deg = 0.0;
  /// The RTK-fixed readings' own mean 3D error against the true antenna [m].
  double rtk_fix_err_m = 0.0;
  RtkTimeFraction rtk_time_fraction;
  NeesSummary nees;
};

/// The chi-square quantile for `dof` degrees of freedom at the standard
/// normal quantile `z` (Wilson and Hilferty 1931; better than 1 % from
/// about 10 dof).
double chi_square_quantile(double dof, double z);

/// Ground truth is read here and only here: the filters see the twin's
/// encoders, IMU and UBX bytes through the real decoder.
LocalizationBenchmarkResult run_localization_benchmark(const LocalizationBenchmarkOptions& opt);

}  // namespace we::runtime
