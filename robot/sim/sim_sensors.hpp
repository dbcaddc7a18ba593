#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "robot/geometry/geodesy.hpp"
#include "robot/geometry/pose.hpp"
#include "robot/hal/imu.hpp"
#include "robot/sim/gauss_markov.hpp"

namespace we::sim {

/// PhidgetSpatial Precision 3/3/3 (1044): 250 Hz, gyro bias about
/// 0.0015 deg/s (the paper), white noise from the datasheet (fidelity.md §3).
/// Beyond white noise: each axis's bias drifts as a random walk (Kalibr's
/// model, b += sigma_b sqrt(dt) w), each axis has a scale error, and the
/// track links shake the body at v / track_pitch Hz with an amplitude that
/// grows with speed (plus a broadband part). The orientation comes from an
/// attitude filter running on the device's own noisy samples (Mahony's
/// complementary filter, x-io's default gain): under acceleration and in
/// turns its roll and pitch lean towards the specific force, as a real
/// AHRS's do. The error sources beyond white noise and the constant bias
/// default to off; config/wetexplorer.yaml (the device) and the profiles in
/// config/sim (the vibration of their ground) set them.
struct ImuSimParams {
  double rate_hz = 250.0;
  double gyro_bias_dps = 0.0015;       ///< 1 sigma of each axis's initial bias [deg/s]
  double gyro_noise_dps = 0.095;       ///< white noise per sample [deg/s]
  double gyro_bias_walk_dps = 0.0;     ///< bias random walk [deg/s / sqrt(s)]
  double gyro_scale_sigma = 0.0;       ///< scale error per axis, 1 sigma [1]
  double accel_noise_g = 280e-6;       ///< white noise per sample [g]
  double accel_bias_g = 0.0;           ///< 1 sigma of each axis's initial bias [g]
  double accel_bias_walk_g = 0.0;      ///< bias random walk [g / sqrt(s)]
  double accel_scale_sigma = 0.0;      ///< [1]
  double vibration_g_per_mps = 0.0;    ///< track vibration, RMS per m/s of speed [g s/m]
  double vibration_dps_per_mps = 0.0;  ///< its share on the gyro [deg/s s/m]
  double track_pitch_m = 0.05;         ///< track link pitch: vibration at v / pitch [m]
  double ahrs_kp = 0.5;                ///< Mahony proportional gain [rad/s]
  double ahrs_ki = 0.0;                ///< Mahony integral gain [rad/s^2]
  geometry::Vec3 p_base_imu = geometry::Vec3(0.0, 0.0, 0.30);  ///< true mounting [m]
  /// True mounting rotation R_base_imu (the core assumes identity).
  geometry::Mat3 R_base_imu = geometry::Mat3::Identity();

  std::vector<std::string> validate() const;
};

/// Dual-antenna RTK (ArduSimple simpleRTK2B heading kit, ZED-F9P) at 5 Hz.
///
/// The error of the main antenna's fix is white noise plus two
/// time-correlated parts (first-order Gauss-Markov, fidelity.md §1-2): the
/// atmosphere and the base station's own error, common to both antennas and
/// slow (tens of minutes), and each antenna's multipath, which wanders over
/// minutes while the robot stands and decorrelates over metres as it drives
/// (the reflectors' geometry changes; the robot's own mast and chamber frame
/// move with it, hence metres, not wavelengths: `multipath_length_m` is an
/// assumption). The moving-base vector carries the difference of the two
/// antennas' multipath plus its own white noise, so the heading error is
/// correlated too. The receiver's carrier solution runs a state machine:
/// fixed, float spells (the float solution wanders off from where the fixed
/// one was), outages followed by a re-convergence in float, and rarely a
/// wrong integer fix (a decimetre step reported as fixed) held for seconds.
/// Spell rates and lengths are assumptions (no published dwell times were
/// found, fidelity.md §2). The bytes of an epoch leave `latency_s` plus up to
/// `latency_jitter_s` after its time of validity (in order: a serial line).
/// The new sources default to off (but for the velocity noise); the
/// profiles in config/sim set them.
struct GnssSimParams {
  double rate_hz = 5.0;
  double horizontal_sigma_m = 0.015;  ///< white, per axis, RTK fixed (the paper: about 1.5 cm)
  double vertical_sigma_m = 0.025;
  double relative_sigma_m = 0.007;   ///< moving-base vector per axis: 0.94 deg at a 0.6 m baseline
  double float_sigma_m = 0.30;       ///< RTK float: how far the solution wanders, per axis
  double float_tau_s = 30.0;         ///< its correlation time [s]
  double multipath_sigma_m = 0.0;    ///< per horizontal axis and antenna; vertical 1.5x [m]
  double multipath_tau_s = 120.0;    ///< standing still [s] (literature: 10-900 s)
  double multipath_length_m = 3.0;   ///< driving [m]
  double atmosphere_sigma_m = 0.0;   ///< per horizontal axis, both antennas; vertical 2x [m]
  double atmosphere_tau_s = 900.0;   ///< [s] (troposphere: 900-2700 s)
  double velocity_sigma_mps = 0.02;  ///< NAV-PVT velocity, white per axis [m/s]
  double latency_s = 0.0;            ///< time of validity to bytes [s]
  double latency_jitter_s = 0.0;     ///< plus up to this, uniform [s]
  double float_spells_per_h = 0.0;   ///< fixed -> float (Poisson) [1/h]
  double float_spell_mean_s = 15.0;  ///< exponential length [s]
  double outages_per_h = 0.0;        ///< fixed -> no fix [1/h]
  double outage_mean_s = 8.0;        ///< [s]
  double reconvergence_s = 0.0;      ///< float after an outage, 0.5-1.5x this (datasheet: < 10 s)
  double wrong_fixes_per_h = 0.0;    ///< a wrong integer fix, reported as fixed [1/h]
  double wrong_fix_offset_m = 0.24;  ///< its horizontal step (an L2 wavelength) [m]
  double wrong_fix_mean_s = 4.0;     ///< held this long, then float while it re-fixes [s]
  geometry::Vec3 p_base_main = geometry::Vec3(-0.30, 0.0, 0.65);  ///< true antenna positions [m]
  geometry::Vec3 p_base_aux = geometry::Vec3(0.30, 0.0, 0.65);
  /// [start, end) windows of sim time [s] with no fix, and with RTK float only.
  std::vector<std::pair<double, double>> outages;
  std::vector<std::pair<double, double>> float_windows;

  std::vector<std::string> validate() const;
};

/// The receiver's carrier solution as it truly is (kWrongFix is reported
/// as fixed).
enum class RtkState { kFixed, kFloat, kNoFix, kWrongFix };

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
  /// The gyro's bias now, in the IMU's axes [rad/s] (ground truth).
  const geometry::Vec3& gyro_bias() const { return bias_; }
  const geometry::Vec3& accel_bias() const { return accel_bias_; }  ///< [m/s^2]
  /// Silent: the device keeps measuring (its AHRS integrates on) but no
  /// sample reaches poll(), as when its USB link hangs.
  void set_silent(bool silent) { silent_ = silent; }

 private:
  ImuSimParams params_;
  std::mt19937_64 rng_;
  std::mt19937_64 drift_rng_;  // bias walks, scale errors, vibration
  geometry::Vec3 bias_;
  geometry::Vec3 accel_bias_ = geometry::Vec3::Zero();
  geometry::Vec3 gyro_scale_ = geometry::Vec3::Ones();
  geometry::Vec3 accel_scale_ = geometry::Vec3::Ones();
  geometry::Vec3 vibration_phase_ = geometry::Vec3::Zero();
  geometry::Quat q_ahrs_ = geometry::Quat::Identity();  // q_enu_imu of the device's filter
  geometry::Vec3 ahrs_integral_ = geometry::Vec3::Zero();
  double next_s_ = 0.0;
  double last_s_ = -1.0;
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
  /// The solution of the last epoch (ground truth, for tests and benchmarks).
  RtkState state() const { return reported_; }
  /// The main antenna's true error at the last epoch, ENU [m].
  const geometry::Vec3& error() const { return error_; }

 private:
  struct Epoch {
    double release_s;
    std::vector<std::uint8_t> bytes;
  };
  void step_state(double dt);

  GnssSimParams params_;
  bool forced_outage_ = false;
  bool forced_float_ = false;
  geometry::LocalTangentPlane ltp_;
  std::mt19937_64 rng_;        // white noise
  std::mt19937_64 slow_rng_;   // the correlated errors and the latency
  std::mt19937_64 state_rng_;  // the carrier solution's spells
  GaussMarkov atmosphere_[3], multipath_main_[3], multipath_aux_[3], float_wander_[3];
  geometry::Vec3 wrong_offset_ = geometry::Vec3::Zero();
  RtkState state_ = RtkState::kFixed;
  RtkState reported_ = RtkState::kFixed;
  double state_left_s_ = 0.0;  // of a spell, an outage or a wrong fix
  double reconverge_s_ = 0.0;  // float still to come after it
  double last_s_ = -1.0;
  geometry::Vec2 last_p_main_ = geometry::Vec2::Zero();
  geometry::Vec2 last_p_aux_ = geometry::Vec2::Zero();
  geometry::Vec3 error_ = geometry::Vec3::Zero();
  double next_s_ = 0.0;
  double last_release_s_ = 0.0;
  std::vector<Epoch> in_flight_;
  std::vector<std::uint8_t> out_;
};

}  // namespace we::sim
