#pragma once

#include <cstdint>
#include <string>
#include <variant>

#include "robot/geometry/geodesy.hpp"
#include "robot/geometry/pose.hpp"
#include "robot/hal/battery.hpp"
#include "robot/kinematics/tracked_kinematics.hpp"

namespace we::runtime {

enum class RobotMode {
  kIdle,    ///< motors held at zero, waiting for a command
  kDemo,    ///< driving the site's scripted demo route
  kTeleop,  ///< following operator twists (dead-man timeout)
  kEStop,   ///< emergency stop latched: motors zero until released
};
const char* to_string(RobotMode mode);

/// The latest state of the robot, published on the loop at the telemetry rate.
/// Pose and twist are the core's estimate, never the twin's ground truth.
struct Telemetry {
  std::uint64_t seq = 0;
  double sim_time_s = 0.0;   ///< loop clock [s] (real time on hardware)
  bool simulated = true;
  RobotMode mode = RobotMode::kIdle;
  geometry::Vec3 p_map_base = geometry::Vec3::Zero();  ///< [m]
  geometry::Rpy rpy_map_base;                          ///< [rad]
  geometry::Wgs84 wgs84;                               ///< base_link origin
  kinematics::Twist2 twist;                            ///< estimated body twist [m/s, rad/s]
  double left_rpm_cmd = 0.0;                           ///< motor set-points [r/min]
  double right_rpm_cmd = 0.0;
  double left_rpm = 0.0;                               ///< measured motor speeds [r/min]
  double right_rpm = 0.0;
  hal::BatterySample battery;
  double odometry_distance_m = 0.0;                    ///< distance driven per encoders [m]
  std::uint64_t demo_laps = 0;
  std::uint64_t loop_overruns = 0;
  std::uint64_t records_dropped = 0;                   ///< storage queue overflow count
};

enum class EventLevel { kInfo, kWarning, kError };
const char* to_string(EventLevel level);

struct Event {
  double sim_time_s = 0.0;
  EventLevel level = EventLevel::kInfo;
  std::string kind;     ///< machine-readable, e.g. "estop", "mode"
  std::string message;  ///< for people
};

// Commands posted through RobotHandle; validated there, applied on the loop.
struct EStop {};
struct ReleaseEStop {};
struct SetDemo {
  bool enabled = true;
};
/// Operator twist; the robot stops when none arrives within teleop_timeout_s.
struct Teleop {
  kinematics::Twist2 twist;
};
using Command = std::variant<EStop, ReleaseEStop, SetDemo, Teleop>;

struct CommandResult {
  bool accepted = false;
  std::string message;
};

// Records the loop hands to storage.
struct PoseRecord {
  double t_s = 0.0;  ///< loop clock [s]
  double x = 0.0, y = 0.0, z = 0.0;             ///< p_map_base [m]
  double roll = 0.0, pitch = 0.0, yaw = 0.0;    ///< [rad]
  double vx = 0.0, wz = 0.0;                    ///< [m/s, rad/s]
  std::string source = "odometry";              ///< which estimate produced it
};
struct EventRecord {
  Event event;
};
using Record = std::variant<PoseRecord, EventRecord>;

/// Where the loop sends records. offer() must never block: it returns false
/// when the record had to be dropped (queue full).
class RecordSink {
 public:
  virtual ~RecordSink() = default;
  virtual bool offer(Record record) noexcept = 0;
};

}  // namespace we::runtime
