#pragma once

#include <optional>

#include "robot/control/velocity_loop.hpp"
#include "robot/hal/drive.hpp"
#include "robot/kinematics/tracked_kinematics.hpp"
#include "robot/time/clock.hpp"

namespace we::runtime {

/// The last step of every control tick: the lift interlock (no driving
/// unless the chamber is home and locked), the per-track velocity loop on
/// the encoders' measured speed, and the set-points to the motor
/// controller, sent every tick (zero included) so that its watchdog stays
/// fed. Loop thread only.
class MotionOutput {
 public:
  /// `drive` outlives the output.
  MotionOutput(const control::VelocityLoopParams& params,
               const kinematics::TrackedKinematics& kinematics, hal::DriveController& drive);

  /// Drives the body twist `cmd` [m/s, rad/s] for this tick of `dt` [s];
  /// `motion_allowed` false (the lift is not home and locked) holds any
  /// motion at zero. Returns true on the first tick of such a hold (one
  /// event per wait, not one per tick).
  bool drive(kinematics::Twist2 cmd, bool motion_allowed,
             const std::optional<hal::EncoderSample>& encoders, time::Time now, double dt);
  /// The emergency stop: zero set-points, the loop's state dropped, the
  /// controller told to stop at once.
  void stop();
  /// The set-points last sent [r/min].
  const kinematics::TrackRpm& rpm_cmd() const { return rpm_cmd_; }

 private:
  /// An encoder report older than this is stale: the loop must not wind up
  /// on it [s].
  static constexpr double kEncoderFreshS = 0.2;

  const kinematics::TrackedKinematics& kinematics_;
  hal::DriveController& drive_;
  control::VelocityLoop velocity_loop_;
  kinematics::TrackRpm rpm_cmd_;
  bool hold_reported_ = false;
};

}  // namespace we::runtime
