#pragma once

#include <vector>

#include "robot/hal/analyzer.hpp"
#include "robot/hal/battery.hpp"
#include "robot/hal/camera.hpp"
#include "robot/hal/drive.hpp"
#include "robot/hal/imu.hpp"
#include "robot/hal/lift_link.hpp"
#include "robot/time/clock.hpp"

namespace we::hal {

/// Everything the robot core talks to. The robot's drivers and the digital
/// twin both implement it; the core never knows which one it has, except
/// through simulated() for telemetry.
class DeviceSet {
 public:
  virtual ~DeviceSet() = default;
  virtual DriveController& drive() = 0;
  virtual Battery& battery() = 0;
  /// The lift controller's serial line; null when the robot has no lift.
  virtual LiftLink* lift() { return nullptr; }
  /// The IMU; null when there is none.
  virtual Imu* imu() { return nullptr; }
  /// The dual-antenna RTK receiver's serial line; null when there is none.
  virtual GnssReceiver* gnss() { return nullptr; }
  /// The RGB-D cameras (forward terrain view, target view).
  virtual std::vector<RgbdCamera*> cameras() { return {}; }
  /// The gas analyzers on the chamber line.
  virtual std::vector<Analyzer*> analyzers() { return {}; }
  virtual bool simulated() const = 0;
  /// A simulated world must be stepped on the robot loop at this rate [Hz];
  /// 0 for real hardware (drivers run on their own).
  virtual double step_rate_hz() const { return 0.0; }
  /// Advances a simulated world to `now`. No-op on hardware.
  virtual void step(time::Time /*now*/) {}
};

}  // namespace we::hal
