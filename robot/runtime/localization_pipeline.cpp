#include "robot/runtime/localization_pipeline.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>

#include "robot/common/checks.hpp"
#include "robot/geometry/angles.hpp"

namespace we::runtime {

namespace {
// Before any twist went in: the next one is due at once.
constexpr time::Time kLongAgo{std::numeric_limits<std::int64_t>::min() / 2};

// Adds the wall time of `f` to `ns` and counts one call.
template <class F>
void timed(double& ns, std::size_t& count, F&& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  ns += std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
  ++count;
}
}  // namespace

std::vector<std::string> LocalizationParams::validate() const {
  std::vector<std::string> errors;
  common::add_prefixed(errors, "velocity.", velocity.validate());
  common::add_prefixed(errors, "position.", position.validate());
  common::require_positive(errors, "output_rate_hz", output_rate_hz);
  common::require_positive(errors, "twist_rate_hz", twist_rate_hz);
  common::require_positive(errors, "stationary_twist_rate_hz", stationary_twist_rate_hz);
  if (stationary_twist_rate_hz > twist_rate_hz)
    errors.push_back("stationary_twist_rate_hz: must not exceed twist_rate_hz (got " +
                     common::format_value(stationary_twist_rate_hz) + " Hz over " +
                     common::format_value(twist_rate_hz) + " Hz)");
  common::require_non_negative(errors, "stationary_after_s", stationary_after_s);
  common::require_non_negative(errors, "stationary_max_speed_mps", stationary_max_speed_mps);
  common::require_non_negative(errors, "stationary_max_yaw_rate_rps", stationary_max_yaw_rate_rps);
  common::require_positive(errors, "accel_range_mps2", accel_range_mps2);
  common::add_prefixed(errors, "attitude.", attitude.validate());
  common::require_positive(errors, "encoder_accel_tau_s", encoder_accel_tau_s);
  if (!(gnss_latency_s >= 0.0 && gnss_latency_s < 0.5))
    common::fail(errors, "gnss_latency_s", "must be within [0, 0.5) s", gnss_latency_s);
  common::require_positive(errors, "ring_landmarks.sigma_m", ring_landmarks.sigma_m);
  common::require_non_negative(errors, "ring_landmarks.sigma_per_m", ring_landmarks.sigma_per_m);
  return errors;
}

LocalizationPipeline::LocalizationPipeline(const LocalizationParams& params,
                                           const kinematics::TrackedKinematics& kinematics,
                                           const geometry::Wgs84& datum,
                                           const geometry::Isometry3& T_map_base0)
    : params_(params),
      kinematics_(kinematics),
      ltp_(datum),
      velocity_(params.velocity),
      position_(params.position, T_map_base0),
      odometry_(T_map_base0),
      kinematic_pose_(geometry::to_pose2(T_map_base0)),
      attitude_(params.attitude),
      gnss_latency_ns_(std::llround(params.gnss_latency_s * 1e9)),
      twist_period_(time::from_seconds(1.0 / params.twist_rate_hz)),
      stationary_period_(time::from_seconds(1.0 / params.stationary_twist_rate_hz)),
      stationary_after_(time::from_seconds(params.stationary_after_s)) {}

void LocalizationPipeline::on_encoders(const hal::EncoderSample& s) {
  if (last_encoders_) {
    // Counts are integers: unchanged means the tracks stood (a speed in
    // r/min may carry the controller's noise at rest).
    if (s.left_count != last_encoders_->left_count || s.right_count != last_encoders_->right_count)
      counts_still_since_.reset();
    else if (!counts_still_since_)
      counts_still_since_ = last_encoders_->stamp;
    const double dt = time::to_seconds(s.stamp - last_encoders_->stamp);
    if (dt > 0.0 && dt < 1.0) {
      // The controller's r/min is the mean over its window, so it holds for the whole dt.
      const double vx_before = encoder_twist_.vx;
      encoder_twist_ = kinematics_.forward(s.left_motor_rpm, s.right_motor_rpm);
      const double k = dt / (dt + params_.encoder_accel_tau_s);
      encoder_accel_ += k * ((encoder_twist_.vx - vx_before) / dt - encoder_accel_);
      kinematic_pose_ = kinematics::integrate(kinematic_pose_, encoder_twist_, dt);
      distance_m_ += std::abs(encoder_twist_.vx) * dt;
      velocity_.add_odometry({s.stamp, encoder_twist_.vx, encoder_twist_.wz});
    }
  }
  last_encoders_ = s;
}

// The twist is read after each gyro update: between the encoder update and
// the next IMU sample the filter leans on the slipping odometry.
void LocalizationPipeline::on_imu(const std::vector<hal::ImuSample>& samples) {
  for (const hal::ImuSample& raw : samples) {
    const bool clipped = raw.specific_force.cwiseAbs().maxCoeff() >= params_.accel_range_mps2;
    if (clipped) ++clipped_accel_;
    hal::ImuSample m = raw;
    if (!params_.device_attitude) {
      // The body's own acceleration, from the twist so far: speeding up
      // along the track and the transport term w x v of a turn.
      const auto before = velocity_.twist(m.stamp);
      geometry::Vec3 a_motion = geometry::Vec3(encoder_accel_, 0.0, 0.0);
      if (before.valid) a_motion += before.w.cross(before.v);
      const double dt = last_imu_ ? time::to_seconds(m.stamp - last_imu_->stamp) : 0.0;
      attitude_.update(m.angular_velocity, m.specific_force, a_motion,
                       dt > 0.0 && dt < 1.0 ? dt : 0.0);
      if (attitude_.initialised()) m.orientation = attitude_.orientation();
    }
    velocity_.add_imu(m, !clipped);
    const auto rpy = geometry::rpy_from_rotation(m.orientation.toRotationMatrix());
    if (last_imu_) {
      const double dt = time::to_seconds(m.stamp - last_imu_->stamp);
      if (dt > 0.0 && dt < 1.0) {
        const auto twist = velocity_.twist(m.stamp);
        odometry_.integrate(twist.v, twist.w, rpy.roll, rpy.pitch, dt);
        const bool was_stationary = stationary_;
        stationary_ = counts_still_since_ && m.stamp - *counts_still_since_ >= stationary_after_ &&
                      twist.v.norm() < params_.stationary_max_speed_mps &&
                      twist.w.norm() < params_.stationary_max_yaw_rate_rps;
        // Moving again: this sample's twist goes in at once.
        if (was_stationary && !stationary_) last_twist_out_ = kLongAgo;
        const time::Time period = stationary_ ? stationary_period_ : twist_period_;
        if (twist.valid && m.stamp - last_twist_out_ >= period) {
          last_twist_out_ = m.stamp;
          timed(update_ns_, updates_, [&] {
            // Less the accelerometer's bias the velocity UKF has learned.
            const geometry::Vec3 f =
                m.specific_force - geometry::Vec3(0.0, 0.0, velocity_.accel_bias_z());
            position_.add_twist(m.stamp, twist.v, twist.w, twist.cov,
                                clipped ? std::nullopt : std::optional(f));
          });
          timed(update_ns_, updates_,
                [&] { position_.add_attitude(m.stamp, rpy.roll, rpy.pitch); });
        }
      }
    }
    last_imu_ = m;
  }
}

void LocalizationPipeline::on_gnss(const std::vector<hal::drivers::GnssMessage>& messages,
                                   time::Time arrival) {
  for (const auto& msg : messages) {
    if (const auto* pvt = std::get_if<hal::drivers::UbxNavPvt>(&msg)) {
      const std::int64_t offset =
          arrival.count() - static_cast<std::int64_t>(pvt->itow_ms) * 1'000'000;
      // The smallest delay seen is the transport latency; a week rollover
      // (offset jumps by a week) restarts the estimate.
      if (!itow_offset_ns_ || offset < *itow_offset_ns_ ||
          offset - *itow_offset_ns_ > 3'600'000'000'000LL)
        itow_offset_ns_ = offset;
      if (pending_pvt_) emit_fix(*pending_pvt_, nullptr);  // its RELPOSNED never came
      pending_pvt_ = *pvt;
    } else if (const auto* rel = std::get_if<hal::drivers::UbxRelPosNed>(&msg)) {
      if (pending_pvt_ && pending_pvt_->itow_ms == rel->itow_ms) {
        emit_fix(*pending_pvt_, rel);
        pending_pvt_.reset();
      }
    }
  }
}

void LocalizationPipeline::on_ring_landmark(const geometry::Vec3& p_odom_ring,
                                            const geometry::Isometry3& T_odom_base_capture,
                                            const geometry::Vec2& p_map_survey) {
  if (!params_.ring_landmarks.enabled || !last_imu_) return;
  const geometry::Isometry3 T_odom_base = odometry_.pose();  // at the newest IMU sample
  const double driven = (T_odom_base.translation() - T_odom_base_capture.translation()).norm();
  localization::LandmarkFix fix;
  fix.stamp = last_imu_->stamp;
  fix.p_base_landmark = T_odom_base.inverse() * p_odom_ring;
  fix.p_map_landmark = p_map_survey;
  fix.sigma_m = params_.ring_landmarks.sigma_m + params_.ring_landmarks.sigma_per_m * driven;
  timed(update_ns_, updates_, [&] { position_.add_landmark(fix); });
}

void LocalizationPipeline::emit_fix(const hal::drivers::UbxNavPvt& pvt,
                                    const hal::drivers::UbxRelPosNed* rel) {
  if (static_cast<std::int64_t>(pvt.itow_ms) == last_itow_ms_) return;
  last_itow_ms_ = pvt.itow_ms;
  localization::GnssFix fix;
  // The smallest delay seen is the receiver's own latency plus the clocks'
  // offset; its latency is a calibration (measured against the PPS), so
  // what remains is the time of validity on the robot clock.
  fix.stamp = time::Time(static_cast<std::int64_t>(pvt.itow_ms) * 1'000'000 + *itow_offset_ns_ -
                         gnss_latency_ns_);
  fix.position_valid = pvt.gnss_fix_ok && pvt.fix_type >= 3 && pvt.fix_type != 5;
  fix.carr_soln = pvt.carr_soln;
  fix.p_map_antenna = ltp_.to_map({pvt.lat_deg, pvt.lon_deg, pvt.height_m});
  fix.h_acc_m = pvt.h_acc_m;
  fix.v_acc_m = pvt.v_acc_m;
  if (rel != nullptr && rel->heading_valid() && rel->carr_soln() == 2) {
    fix.heading_valid = true;
    // NED heading clockwise from north -> ENU yaw counter-clockwise from east.
    fix.yaw_baseline_rad =
        geometry::wrap_angle(std::numbers::pi / 2.0 - geometry::deg_to_rad(rel->heading_deg));
    fix.heading_acc_rad = geometry::deg_to_rad(rel->acc_heading_deg);
  }
  last_fix_ = fix;
  timed(update_ns_, updates_, [&] { position_.add_gnss(fix); });
}

}  // namespace we::runtime
