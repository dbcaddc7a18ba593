#pragma once

#include <string>
#include <vector>

#include "robot/kinematics/tracked_kinematics.hpp"

namespace we::control {

/// A PID controller with conditional-integration anti-windup: the integral
/// only grows while the output is inside its limit (or the error pulls it
/// back in), and it is clamped besides.
struct PidParams {
  double kp = 0.0;              ///< output per unit of error
  double ki = 0.0;              ///< output per unit of error-second [1/s]
  double kd = 0.0;              ///< output per unit of error rate [s]
  double integral_limit = 0.0;  ///< |ki * integral| never exceeds this (output units)
  double output_limit = 0.0;    ///< |output| never exceeds this

  std::vector<std::string> validate() const;
};

class Pid {
 public:
  /// Throws std::invalid_argument for invalid params.
  explicit Pid(const PidParams& params);
  /// One step: `error` (setpoint - measurement), `dt` [s] > 0.
  double update(double error, double dt);
  void reset();
  double integral_term() const { return params_.ki * integral_; }

 private:
  PidParams params_;
  double integral_ = 0.0;
  double last_error_ = 0.0;
  bool has_last_ = false;
};

/// The velocity loop the paper added outdoors: the commanded twist goes
/// through inverse kinematics to a motor speed per track, and a PID per
/// track on the encoder-measured motor speed adds what the motor controller
/// does not deliver under load (soft peat, a slope, the scrub of a skid turn).
/// The feedforward is the kinematic set-point itself, so with the PID off
/// the robot drives exactly as without the loop. The motor controller's
/// watchdog stays the last line: this loop only shapes set-points.
struct VelocityLoopParams {
  bool enabled = true;
  double kp = 0.6;                  ///< set-point r/min added per r/min of error
  double ki = 4.0;                  ///< per r/min-second of error [1/s]
  double kd = 0.0;                  ///< [s]
  double max_correction_rpm = 900;  ///< |PID output| limit per track [r/min]
  double stop_rpm = 5.0;  ///< a target and a measurement both below this: the loop rests [r/min]

  std::vector<std::string> validate() const;
};

class VelocityLoop {
 public:
  /// Throws std::invalid_argument for invalid params.
  VelocityLoop(const VelocityLoopParams& params, const kinematics::TrackedKinematics& kinematics);

  /// Motor set-points for `cmd` given the measured motor speeds [r/min];
  /// `dt` [s] since the last call. Limited to the motor's r/min; a
  /// saturated side scales the other so the curvature holds.
  kinematics::TrackRpm update(const kinematics::Twist2& cmd, double measured_left_rpm,
                              double measured_right_rpm, double dt);
  /// Forgets the integral (e-stop, mode change).
  void reset();
  const VelocityLoopParams& params() const { return params_; }

 private:
  VelocityLoopParams params_;
  kinematics::TrackedKinematics kinematics_;
  Pid left_;
  Pid right_;
};

}  // namespace we::control
