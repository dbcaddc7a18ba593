#include "robot/control/tcp_aligner.hpp"

#include <algorithm>
#include <cmath>

#include "robot/common/checks.hpp"

namespace we::control {

std::vector<std::string> TcpAlignerParams::validate() const {
  std::vector<std::string> e;
  common::require_positive(e, "kp_along", kp_along);
  common::require_non_negative(e, "ki_along", ki_along);
  common::require_positive(e, "kp_across", kp_across);
  common::require_non_negative(e, "ki_across", ki_across);
  common::require_non_negative(e, "integral_limit_m_s", integral_limit_m_s);
  common::require_positive(e, "max_speed_mps", max_speed_mps);
  common::require_positive(e, "max_yaw_rate_rps", max_yaw_rate_rps);
  common::require_positive(e, "max_accel_mps2", max_accel_mps2);
  common::require_non_negative(e, "min_speed_mps", min_speed_mps);
  if (!(min_speed_mps < max_speed_mps))
    common::fail(e, "min_speed_mps", "must be below max_speed_mps", min_speed_mps);
  common::require_positive(e, "tolerance_m", tolerance_m);
  common::require_positive(e, "settle_m", settle_m);
  if (!(settle_m <= tolerance_m)) common::fail(e, "settle_m", "must be <= tolerance_m", settle_m);
  common::require_non_negative(e, "settle_s", settle_s);
  common::require_positive(e, "timeout_s", timeout_s);
  common::require_positive(e, "tcp_offset_x_m", tcp_offset_x_m);
  common::require_non_negative(e, "pivot_above_rim_m", pivot_above_rim_m);
  return e;
}

const char* to_string(AlignState s) {
  switch (s) {
    case AlignState::kIdle:
      return "idle";
    case AlignState::kAligning:
      return "aligning";
    case AlignState::kAligned:
      return "aligned";
    case AlignState::kTimeout:
      return "timeout";
  }
  return "unknown";
}

TcpAligner::TcpAligner(const TcpAlignerParams& params)
    : params_(common::validated(params, "tcp aligner")) {}

void TcpAligner::start(const geometry::Vec2& p_odom_ring, double collar_height_m, double now_s) {
  target_ = p_odom_ring;
  collar_height_m_ = collar_height_m;
  started_s_ = last_s_ = now_s;
  within_since_s_ = -1.0;
  int_x_ = int_y_ = 0.0;
  v_prev_ = 0.0;
  state_ = AlignState::kAligning;
}

void TcpAligner::retarget(const geometry::Vec2& p_odom_ring) { target_ = p_odom_ring; }

void TcpAligner::stop() { state_ = AlignState::kIdle; }

geometry::Vec2 TcpAligner::predicted_tcp(const geometry::Isometry3& T_odom_base) const {
  if (!params_.gravity_correction) {
    // The tcp frame projected on the plane: right on level ground only.
    const geometry::Pose2 p = geometry::to_pose2(T_odom_base);
    return {p.x + params_.tcp_offset_x_m * std::cos(p.yaw),
            p.y + params_.tcp_offset_x_m * std::sin(p.yaw)};
  }
  // At touch-down the rim rests on the collar and the pivot is
  // pivot_above_rim_m above it, on the carriage's axis (base_link z); the
  // chamber hangs plumb below the pivot, so it lands where the pivot is.
  const double pivot_z = collar_height_m_ + params_.pivot_above_rim_m;
  const geometry::Vec3 p = T_odom_base * geometry::Vec3(params_.tcp_offset_x_m, 0.0, pivot_z);
  return p.head<2>();
}

AlignOutput TcpAligner::update(const geometry::Isometry3& T_odom_base, double now_s) {
  AlignOutput out;
  out.state = state_;
  out.p_tcp = predicted_tcp(T_odom_base);
  out.error_m = (target_ - out.p_tcp).norm();
  if (state_ != AlignState::kAligning) return out;
  const double dt = std::max(0.0, now_s - last_s_);
  last_s_ = now_s;
  if (now_s - started_s_ > params_.timeout_s) {
    state_ = out.state = AlignState::kTimeout;
    return out;
  }
  if (out.error_m <= params_.tolerance_m) {
    if (within_since_s_ < 0.0) within_since_s_ = now_s;
    if (out.error_m <= params_.settle_m || now_s - within_since_s_ >= params_.settle_s) {
      state_ = out.state = AlignState::kAligned;
      return out;
    }
  } else {
    within_since_s_ = -1.0;
  }
  const double yaw = geometry::to_pose2(T_odom_base).yaw;
  const geometry::Vec2 d = target_ - out.p_tcp;
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double ex = c * d.x() + s * d.y();   // along the heading, TCP frame
  const double ey = -s * d.x() + c * d.y();  // to the left
  auto pi = [&](double kp, double ki, double e, double& integral) {
    const double trial =
        std::clamp(integral + e * dt, -params_.integral_limit_m_s, params_.integral_limit_m_s);
    return std::pair{kp * e + ki * trial, trial};
  };
  auto [ux, ix] = pi(params_.kp_along, params_.ki_along, ex, int_x_);
  auto [uy, iy] = pi(params_.kp_across, params_.ki_across, ey, int_y_);
  // The lever of the TCP about the base: the pivot's horizontal offset.
  const double lever = params_.tcp_offset_x_m;
  double v = ux;
  double w = uy / lever;
  // Limits scale both together, so the TCP keeps heading for the ring.
  const double scale =
      std::max({1.0, std::abs(v) / params_.max_speed_mps, std::abs(w) / params_.max_yaw_rate_rps});
  const bool saturated = scale > 1.0;
  v /= scale;
  w /= scale;
  // Tracks stall below a few mm/s: the last millimetres get the least speed
  // that still moves the TCP, in the direction the law asks.
  const double tcp_speed = std::hypot(v, w * lever);
  if (tcp_speed > 0.0 && tcp_speed < params_.min_speed_mps) {
    v *= params_.min_speed_mps / tcp_speed;
    w *= params_.min_speed_mps / tcp_speed;
  }
  if (dt > 0.0) {
    const double dv = params_.max_accel_mps2 * dt;
    v = std::clamp(v, v_prev_ - dv, v_prev_ + dv);
  }
  v_prev_ = v;
  // Anti-windup: the integrals only move while the output is not limited.
  if (!saturated) {
    int_x_ = ix;
    int_y_ = iy;
  }
  out.cmd = {v, w};
  return out;
}

}  // namespace we::control
