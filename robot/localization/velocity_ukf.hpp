#pragma once

#include <optional>
#include <string>
#include <vector>

#include "robot/hal/imu.hpp"
#include "robot/localization/measurements.hpp"
#include "robot/localization/ukf.hpp"

namespace we::localization {

/// Noise of the velocity UKF. Odometry is trusted less the faster the robot
/// drives and the harder it turns, because that is when tracks slip (the
/// ICR shift makes the encoder yaw rate 10-50 % too high on grass).
struct VelocityUkfParams {
  UnscentedParams unscented;
  double odom_vx_sigma_mps = 0.01;       ///< at rest [m/s]
  double odom_vx_sigma_per_mps = 0.05;   ///< growth with |vx| [1]
  double odom_vx_sigma_per_rps = 0.03;   ///< growth with |wz| [m/rad]
  double odom_vy_sigma_mps = 0.005;      ///< the no-side-slip constraint at rest [m/s]
  double odom_vy_sigma_per_mps2 = 0.15;  ///< growth with |vx wz| [s]
  /// The no-vertical-speed constraint; larger where the body heaves [m/s].
  double odom_vz_sigma_mps = 0.02;
  double odom_wz_sigma_rps = 0.02;     ///< [rad/s]
  double odom_wz_sigma_per_rps = 0.4;  ///< growth with |wz| (the ICR shift) [1]
  double gyro_sigma_dps = 0.1;         ///< PhidgetSpatial white noise per sample [deg/s]
  double accel_sigma_mps2 = 0.05;      ///< accelerometer noise plus vibration [m/s^2]
  double accel_random_walk = 4.0;      ///< process noise of the acceleration [m/s^3 / sqrt(Hz)]
  double rate_random_walk = 1.0;       ///< process noise of the body rates [rad/s^2 / sqrt(Hz)]
  double velocity_random_walk = 0.05;  ///< extra velocity process noise [m/s / sqrt(s)]
  /// The accelerometer's error along its z axis: a bias, and its scale
  /// error on the 1 g it always feels (0.3 % is 0.03 m/s^2). Integrated,
  /// it is a vertical speed the loose vz constraint would let through.
  double accel_bias_sigma_mps2 = 0.05;   ///< initial uncertainty [m/s^2]
  double accel_bias_random_walk = 1e-4;  ///< [m/s^2 / sqrt(s)]
  double odometry_timeout_s = 0.5;       ///< no encoders for this long: twist invalid
  double imu_timeout_s = 0.1;

  std::vector<std::string> validate() const;
};

/// The velocity UKF: body-frame linear velocity, angular rate and linear
/// acceleration, and the accelerometer's bias along z (10 states) from
/// encoder odometry, the gyro and the accelerometer (gravity removed with
/// the attitude's roll and pitch).
class VelocityUkf {
 public:
  struct Twist {
    time::Time stamp{0};
    geometry::Vec3 v = geometry::Vec3::Zero();  ///< base_link [m/s]
    geometry::Vec3 w = geometry::Vec3::Zero();  ///< base_link [rad/s]
    Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Identity();
    bool valid = false;  ///< odometry and IMU both fresh
  };

  /// Throws std::invalid_argument for invalid params.
  explicit VelocityUkf(const VelocityUkfParams& params);

  void add_odometry(const OdometryTwist& m);
  /// `with_accelerometer` false: the gyro alone (a clipped accelerometer sample).
  void add_imu(const hal::ImuSample& m, bool with_accelerometer = true);
  Twist twist(time::Time now) const;
  /// The accelerometer's bias along its z axis, as learned [m/s^2].
  double accel_bias_z() const;

 private:
  void predict_to(time::Time t);

  using Filter = Ukf<10>;
  VelocityUkfParams params_;
  Filter ukf_;
  std::optional<time::Time> t_;
  std::optional<time::Time> last_odom_;
  std::optional<time::Time> last_imu_;
};

}  // namespace we::localization
