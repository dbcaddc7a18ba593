#include "robot/runtime/motion_output.hpp"

namespace we::runtime {

MotionOutput::MotionOutput(const control::VelocityLoopParams& params,
                           const kinematics::TrackedKinematics& kinematics,
                           hal::DriveController& drive)
    : kinematics_(kinematics), drive_(drive), velocity_loop_(params, kinematics) {}

bool MotionOutput::drive(kinematics::Twist2 cmd, bool motion_allowed,
                         const std::optional<hal::EncoderSample>& encoders, time::Time now,
                         double dt) {
  bool hold_started = false;
  if (!motion_allowed && (cmd.vx != 0.0 || cmd.wz != 0.0)) {
    cmd = {};
    hold_started = !hold_reported_;
    hold_reported_ = true;
  } else if (motion_allowed) {
    hold_reported_ = false;
  }
  // Twist -> motor set-points through the per-track velocity loop on the
  // encoders' measured speed; the kinematic set-points alone before the
  // first encoder report, or when the reports stopped (a stale speed must
  // not wind the loop up).
  const bool fresh = encoders && time::to_seconds(now - encoders->stamp) < kEncoderFreshS;
  if (!fresh) velocity_loop_.reset();
  rpm_cmd_ =
      fresh ? velocity_loop_.update(cmd, encoders->left_motor_rpm, encoders->right_motor_rpm, dt)
            : kinematics_.inverse(cmd);
  drive_.command_motor_rpm(rpm_cmd_.left, rpm_cmd_.right);
  return hold_started;
}

void MotionOutput::stop() {
  rpm_cmd_ = {};
  velocity_loop_.reset();
  drive_.stop();
}

}  // namespace we::runtime
