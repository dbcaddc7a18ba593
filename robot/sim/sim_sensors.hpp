#pragma once

#include <cstdint>
#include <random>
#include <utility>
#include <vector>

#include "robot/geometry/geodesy.hpp"
#include "robot/geometry/pose.hpp"
#include "robot/hal/imu.hpp"

namespace we::sim {

/// PhidgetSpatial Precision 3/3/3 (1044): 250 Hz, gyro bias about
/// 0.0015 deg/s (the paper), white noise from the datasheet.
struct ImuSimParams {
  double rate_hz = 250.0;
  double gyro_bias_dps = 0.0015;      ///< 1 sigma of each axis's constant bias [deg/s]
  double gyro_noise_dps = 0.095;      ///< white noise per sample [deg/s]
  double accel_noise_g = 280e-6;      ///< white noise per sample [g]
  double ahrs_tilt_noise_deg = 0.02;  ///< white noise on the AHRS roll and pitch [deg]
  geometry::Vec3 p_base_imu = geometry::Vec3(0.0, 0.0, 0.30);  ///< true mounting [m]
};

/// Dual-antenna RTK (ArduSimple simpleRTK2B heading kit, ZED-F9P) at 5 Hz.
struct GnssSimParams {
  double rate_hz = 5.0;
  double horizontal_sigma_m = 0.015;  ///< main antenna, RTK fixed (the paper: about 1.5 cm)
  double vertical_sigma_m = 0.025;
  double relative_sigma_m = 0.007;  ///< moving-base vector per axis: 0.94 deg at a 0.6 m baseline
  double float_sigma_m = 0.30;      ///< RTK float
  geometry::Vec3 p_base_main = geometry::Vec3(-0.30, 0.0, 0.65);  ///< true antenna positions [m]
  geometry::Vec3 p_base_aux = geometry::Vec3(0.30, 0.0, 0.65);
  /// [start, end) windows of sim time [s] with no fix, and with RTK float only.
  std::vector<std::pair<double, double>> outages;
  std::vector<std::pair<double, double>> float_windows;
};

/// What the sensors measure, given the true state.
struct BodyState {
  geometry::Pose2 T_map_base;                ///< planar part: x, y, yaw
  double z = 0.0;                            ///< [m]
  double roll = 0.0, pitch = 0.0;            ///< [rad], ZYX with the planar yaw
  double roll_rate = 0.0, pitch_rate = 0.0;  ///< Euler angle rates [rad/s]
  double vx = 0.0, vy = 0.0, wz = 0.0;       ///< planar twist in the heading frame [m/s, rad/s]
  double ax = 0.0, ay = 0.0;                 ///< planar acceleration in the heading frame [m/s^2]
  double az = 0.0;                           ///< vertical acceleration in map (heave) [m/s^2]

  geometry::Isometry3 T_map_base_3d() const;
};

class SimImu final : public hal::Imu {
 public:
  SimImu(const ImuSimParams& params, std::uint64_t seed);
  std::vector<hal::ImuSample> poll() override;
  void step(double t_s, time::Time stamp, const BodyState& s);
  const geometry::Vec3& gyro_bias() const { return bias_; }
  /// Silent: the device keeps measuring (its AHRS integrates on) but no
  /// sample reaches poll(), as when its USB link hangs.
  void set_silent(bool silent) { silent_ = silent; }

 private:
  ImuSimParams params_;
  std::mt19937_64 rng_;
  geometry::Vec3 bias_;
  double next_s_ = 0.0;
  double last_s_ = -1.0;
  double yaw_ahrs_ = 0.0;
  bool started_ = false;
  bool silent_ = false;
  std::vector<hal::ImuSample> pending_;
};

/// Emits real UBX NAV-PVT and NAV-RELPOSNED v1 frames (valid checksums) at
/// the receiver rate; the robot decodes them with drivers::GnssDecoder.
class SimGnss final : public hal::GnssReceiver {
 public:
  SimGnss(const GnssSimParams& params, const geometry::Wgs84& datum, std::uint64_t seed);
  std::vector<std::uint8_t> read() override;
  void step(double t_s, const BodyState& s);
  /// An outage or RTK float from now on, whatever the windows say (fault injection).
  void force(bool outage, bool rtk_float) {
    forced_outage_ = outage;
    forced_float_ = rtk_float;
  }

 private:
  GnssSimParams params_;
  bool forced_outage_ = false;
  bool forced_float_ = false;
  geometry::LocalTangentPlane ltp_;
  std::mt19937_64 rng_;
  double next_s_ = 0.0;
  std::vector<std::uint8_t> out_;
};

}  // namespace we::sim
