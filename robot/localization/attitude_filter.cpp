#include "robot/localization/attitude_filter.hpp"

#include <cmath>
#include <stdexcept>

#include "robot/common/checks.hpp"
#include "robot/geometry/angles.hpp"
#include "robot/localization/measurements.hpp"

namespace we::localization {

std::vector<std::string> AttitudeFilterParams::validate() const {
  std::vector<std::string> e;
  common::require_positive(e, "kp", kp);
  common::require_non_negative(e, "ki", ki);
  common::require_positive(e, "max_bias_dps", max_bias_dps);
  common::require_positive(e, "accel_gate_mps2", accel_gate_mps2);
  return e;
}

AttitudeFilter::AttitudeFilter(const AttitudeFilterParams& params) : params_(params) {
  if (auto errors = params.validate(); !errors.empty())
    throw std::invalid_argument(common::join_errors("attitude filter", errors));
}

void AttitudeFilter::update(const geometry::Vec3& gyro, const geometry::Vec3& specific_force,
                            const geometry::Vec3& a_motion, double dt) {
  // What gravity alone would make the accelerometer read (+g upwards).
  const geometry::Vec3 g_meas = specific_force - a_motion;
  if (!initialised_) {
    if (!g_meas.allFinite() || g_meas.norm() < 1e-6) return;
    const double roll = std::atan2(g_meas.y(), g_meas.z());
    const double pitch = std::atan2(-g_meas.x(), std::hypot(g_meas.y(), g_meas.z()));
    q_ = geometry::Quat(geometry::rotation_from_rpy({roll, pitch, 0.0}));
    initialised_ = true;
    return;
  }
  if (!(dt > 0.0) || !gyro.allFinite()) return;
  geometry::Vec3 w = gyro - bias_;
  if (g_meas.allFinite() && std::abs(g_meas.norm() - kStandardGravity) < params_.accel_gate_mps2) {
    // Mahony's error: the measured up direction crossed with the estimate's.
    const geometry::Vec3 up_est = q_.conjugate() * geometry::Vec3::UnitZ();
    const geometry::Vec3 err = g_meas.normalized().cross(up_est);
    w += params_.kp * err;
    const double most = geometry::deg_to_rad(params_.max_bias_dps);
    bias_ = (bias_ - params_.ki * err * dt).cwiseMax(-most).cwiseMin(most);
  }
  const double angle = w.norm() * dt;
  if (angle > 0.0) q_ = (q_ * geometry::Quat(Eigen::AngleAxisd(angle, w / w.norm()))).normalized();
}

}  // namespace we::localization
