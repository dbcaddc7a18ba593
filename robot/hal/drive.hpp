#pragma once

#include <cstdint>
#include <optional>

#include "robot/time/clock.hpp"

namespace we::hal {

/// One reading of the motor controller (Roboteq MDC2230 on the robot: `?S`
/// speed and `?C` counts per channel). Motor side of the gearbox.
struct EncoderSample {
  time::Time stamp{0};
  double left_motor_rpm = 0.0;   ///< [r/min], positive drives forward
  double right_motor_rpm = 0.0;  ///< [r/min]
  std::int64_t left_count = 0;   ///< absolute quadrature counts
  std::int64_t right_count = 0;
};

/// The track motor controller.
class DriveController {
 public:
  virtual ~DriveController() = default;
  /// Closed-loop speed set-points [r/min, motor side]. The controller's own
  /// watchdog stops the motors when commands stop arriving.
  virtual void command_motor_rpm(double left, double right) = 0;
  /// Zero speed on both motors at once (the safe state).
  virtual void stop() = 0;
  /// The newest encoder sample, or empty when none arrived since the last poll.
  virtual std::optional<EncoderSample> poll_encoders() = 0;
};

}  // namespace we::hal
