#include "robot/control/velocity_loop.hpp"

#include <algorithm>
#include <cmath>

#include "robot/common/checks.hpp"

namespace we::control {

std::vector<std::string> PidParams::validate() const {
  std::vector<std::string> e;
  common::require_non_negative(e, "kp", kp);
  common::require_non_negative(e, "ki", ki);
  common::require_non_negative(e, "kd", kd);
  common::require_non_negative(e, "integral_limit", integral_limit);
  common::require_positive(e, "output_limit", output_limit);
  return e;
}

Pid::Pid(const PidParams& params) : params_(common::validated(params, "pid")) {}

double Pid::update(double error, double dt) {
  if (!(dt > 0.0) || !std::isfinite(error)) return 0.0;
  const double derivative = has_last_ ? (error - last_error_) / dt : 0.0;
  last_error_ = error;
  has_last_ = true;
  const double p = params_.kp * error;
  const double d = params_.kd * derivative;
  const double limit = params_.output_limit;
  // Conditional integration: grow the integral only if the output it would
  // give stays inside the limit, or if the error drives it back inwards.
  if (params_.ki > 0.0) {
    const double trial = integral_ + error * dt;
    const double out = p + d + params_.ki * trial;
    if (std::abs(out) < limit || error * integral_ < 0.0) integral_ = trial;
    const double cap = params_.integral_limit / params_.ki;
    integral_ = std::clamp(integral_, -cap, cap);
  }
  return std::clamp(p + d + params_.ki * integral_, -limit, limit);
}

void Pid::reset() {
  integral_ = 0.0;
  last_error_ = 0.0;
  has_last_ = false;
}

std::vector<std::string> VelocityLoopParams::validate() const {
  std::vector<std::string> e;
  common::require_non_negative(e, "kp", kp);
  common::require_non_negative(e, "ki", ki);
  common::require_non_negative(e, "kd", kd);
  common::require_positive(e, "max_correction_rpm", max_correction_rpm);
  common::require_non_negative(e, "stop_rpm", stop_rpm);
  return e;
}

namespace {
PidParams track_pid(const VelocityLoopParams& p) {
  return {p.kp, p.ki, p.kd, p.max_correction_rpm, p.max_correction_rpm};
}
}  // namespace

VelocityLoop::VelocityLoop(const VelocityLoopParams& params,
                           const kinematics::TrackedKinematics& kinematics)
    : params_(common::validated(params, "velocity loop")),
      kinematics_(kinematics),
      left_(track_pid(params)),
      right_(track_pid(params)) {}

kinematics::TrackRpm VelocityLoop::update(const kinematics::Twist2& cmd, double measured_left_rpm,
                                          double measured_right_rpm, double dt) {
  kinematics::TrackRpm target = kinematics_.inverse(cmd);
  if (!params_.enabled) return target;
  auto side = [&](Pid& pid, double set, double measured) {
    if (std::abs(set) < params_.stop_rpm && std::abs(measured) < params_.stop_rpm) {
      pid.reset();  // standing: no integral creeping the robot along
      return set;
    }
    return set + pid.update(set - measured, dt);
  };
  kinematics::TrackRpm out;
  out.left = side(left_, target.left, measured_left_rpm);
  out.right = side(right_, target.right, measured_right_rpm);
  out.saturated = target.saturated;
  const double limit = kinematics_.params().max_motor_rpm;
  const double peak = std::max(std::abs(out.left), std::abs(out.right));
  if (peak > limit) {
    out.left *= limit / peak;
    out.right *= limit / peak;
    out.saturated = true;
  }
  return out;
}

void VelocityLoop::reset() {
  left_.reset();
  right_.reset();
}

}  // namespace we::control
