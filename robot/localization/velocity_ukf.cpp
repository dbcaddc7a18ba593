#include "robot/localization/velocity_ukf.hpp"

#include <cmath>
#include <stdexcept>

#include "robot/common/checks.hpp"
#include "robot/geometry/angles.hpp"

namespace we::localization {

namespace {
// v (0-2), w (3-5), a (6-8) in base_link, the accelerometer's bias along its z (9).
using State = Eigen::Matrix<double, 10, 1>;
using Cov = Eigen::Matrix<double, 10, 10>;

Cov initial_covariance(const VelocityUkfParams& p) {
  Cov P = Cov::Identity() * 1e-2;
  P(9, 9) = p.accel_bias_sigma_mps2 * p.accel_bias_sigma_mps2;
  return P;
}
}  // namespace

std::vector<std::string> VelocityUkfParams::validate() const {
  std::vector<std::string> e;
  using common::require_non_negative;
  using common::require_positive;
  require_positive(e, "odom_vx_sigma_mps", odom_vx_sigma_mps);
  require_non_negative(e, "odom_vx_sigma_per_mps", odom_vx_sigma_per_mps);
  require_non_negative(e, "odom_vx_sigma_per_rps", odom_vx_sigma_per_rps);
  require_positive(e, "odom_vy_sigma_mps", odom_vy_sigma_mps);
  require_non_negative(e, "odom_vy_sigma_per_mps2", odom_vy_sigma_per_mps2);
  require_positive(e, "odom_vz_sigma_mps", odom_vz_sigma_mps);
  require_positive(e, "odom_wz_sigma_rps", odom_wz_sigma_rps);
  require_non_negative(e, "odom_wz_sigma_per_rps", odom_wz_sigma_per_rps);
  require_positive(e, "gyro_sigma_dps", gyro_sigma_dps);
  require_positive(e, "accel_sigma_mps2", accel_sigma_mps2);
  require_positive(e, "accel_random_walk", accel_random_walk);
  require_positive(e, "rate_random_walk", rate_random_walk);
  require_non_negative(e, "velocity_random_walk", velocity_random_walk);
  require_positive(e, "accel_bias_sigma_mps2", accel_bias_sigma_mps2);
  require_positive(e, "accel_bias_random_walk", accel_bias_random_walk);
  require_positive(e, "odometry_timeout_s", odometry_timeout_s);
  require_positive(e, "imu_timeout_s", imu_timeout_s);
  return e;
}

VelocityUkf::VelocityUkf(const VelocityUkfParams& params)
    : params_(params), ukf_(params.unscented, State::Zero(), initial_covariance(params)) {
  if (auto errors = params.validate(); !errors.empty())
    throw std::invalid_argument(common::join_errors("velocity ukf", errors));
}

void VelocityUkf::predict_to(time::Time t) {
  if (!t_) {
    t_ = t;
    return;
  }
  const double dt = time::to_seconds(t - *t_);
  if (dt <= 0.0) return;  // a sample a little older than the last: fused at the filter's time
  *t_ = t;
  Cov Q = Cov::Zero();
  const double qv = params_.velocity_random_walk * params_.velocity_random_walk * dt;
  const double qw = params_.rate_random_walk * params_.rate_random_walk * dt;
  const double qa = params_.accel_random_walk * params_.accel_random_walk * dt;
  const double qb = params_.accel_bias_random_walk * params_.accel_bias_random_walk * dt;
  Q.diagonal() << qv, qv, qv, qw, qw, qw, qa, qa, qa, qb;
  ukf_.predict(
      [dt](const State& x) {
        State y = x;
        y.head<3>() += x.segment<3>(6) * dt;  // constant acceleration in the body frame
        return y;
      },
      Q);
}

void VelocityUkf::add_odometry(const OdometryTwist& m) {
  predict_to(m.stamp);
  last_odom_ = m.stamp;
  const auto& p = params_;
  const double avx = std::abs(m.vx), awz = std::abs(m.wz);
  const double s_vx =
      p.odom_vx_sigma_mps + p.odom_vx_sigma_per_mps * avx + p.odom_vx_sigma_per_rps * awz;
  const double s_vy = p.odom_vy_sigma_mps + p.odom_vy_sigma_per_mps2 * avx * awz;
  const double s_wz = p.odom_wz_sigma_rps + p.odom_wz_sigma_per_rps * awz;
  // Tracks hold the body on the ground: no side or vertical speed in base_link
  // (on hummocks the body heaves; odom_vz_sigma_mps says how much).
  Eigen::Matrix<double, 4, 1> z(m.vx, 0.0, 0.0, m.wz);
  Eigen::Matrix<double, 4, 4> R = Eigen::Matrix<double, 4, 4>::Zero();
  const double s_vz = p.odom_vz_sigma_mps;
  R.diagonal() << s_vx * s_vx, s_vy * s_vy, s_vz * s_vz, s_wz * s_wz;
  ukf_.update<4>([](const State& x) { return Eigen::Matrix<double, 4, 1>(x(0), x(1), x(2), x(5)); },
                 z, R);
}

void VelocityUkf::add_imu(const hal::ImuSample& m, bool with_accelerometer) {
  predict_to(m.stamp);
  last_imu_ = m.stamp;
  const double sg = geometry::deg_to_rad(params_.gyro_sigma_dps);
  if (!with_accelerometer) {
    ukf_.update<3>([](const State& x) { return geometry::Vec3(x.segment<3>(3)); },
                   m.angular_velocity, Eigen::Matrix3d::Identity() * sg * sg);
    return;
  }
  const double sa = params_.accel_sigma_mps2;
  // Gravity in the body frame from the AHRS attitude (its yaw does not matter).
  const geometry::Vec3 g_body =
      m.orientation.toRotationMatrix().transpose() * geometry::Vec3(0.0, 0.0, kStandardGravity);
  Eigen::Matrix<double, 6, 1> z;
  z << m.angular_velocity, m.specific_force - g_body;
  Eigen::Matrix<double, 6, 6> R = Eigen::Matrix<double, 6, 6>::Zero();
  R.diagonal() << sg * sg, sg * sg, sg * sg, sa * sa, sa * sa, sa * sa;
  ukf_.update<6>(
      [](const State& x) {
        // The accelerometer feels dv/dt plus the transport term w x v, and
        // its own bias along z (a scale error on gravity acts as one).
        Eigen::Matrix<double, 6, 1> h;
        const geometry::Vec3 v = x.head<3>(), w = x.segment<3>(3);
        h << w, x.segment<3>(6) + w.cross(v) + geometry::Vec3(0.0, 0.0, x(9));
        return h;
      },
      z, R);
}

double VelocityUkf::accel_bias_z() const { return ukf_.x()(9); }

VelocityUkf::Twist VelocityUkf::twist(time::Time now) const {
  Twist t;
  t.stamp = t_.value_or(now);
  t.v = ukf_.x().head<3>();
  t.w = ukf_.x().segment<3>(3);
  t.cov = ukf_.P().topLeftCorner<6, 6>();
  t.valid = last_odom_ && last_imu_ &&
            time::to_seconds(now - *last_odom_) <= params_.odometry_timeout_s &&
            time::to_seconds(now - *last_imu_) <= params_.imu_timeout_s;
  return t;
}

}  // namespace we::localization
