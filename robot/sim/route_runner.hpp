#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "robot/hal/drive.hpp"
#include "robot/hal/imu.hpp"
#include "robot/kinematics/tracked_kinematics.hpp"
#include "robot/sim/twin.hpp"

namespace we::sim {

/// The scripted routes of `wetexplorer simulate`, in `map`, placed relative
/// to the start pose (x ahead, y to the left):
///   loop7m: the paper's localization trajectory, a closed stadium of 7.0 m
///           (two 1.93 m straights, two right-hand half circles of 0.5 m
///           radius) to the right of the start;
///   grid5m: the loop round a 5 m x 5 m ring grid with 1 m clearance (a 7 m
///           square, left turns) starting 0.5 m ahead; on the demo site this
///           is the demo route.
/// Waypoints are 5 cm apart; both are closed (the last point joins the first).
/// Empty for an unknown name.
std::vector<geometry::Vec2> scripted_route(std::string_view name,
                                           const geometry::Pose2& T_map_start);
/// The names scripted_route knows, for messages.
inline constexpr std::string_view kScriptedRoutes = "loop7m, grid5m";

/// A pure-pursuit driver for scripted test runs. It is the test harness, not
/// the robot: it steers on the twin's ground truth, as a Gazebo test script
/// would, so a route is the same for every estimator under test.
struct ScriptedDriveParams {
  double speed_mps = 0.5;           ///< the paper's localization runs [m/s]
  double lookahead_m = 0.30;        ///< pure-pursuit lookahead [m]
  double max_yaw_rate_rps = 1.8;    ///< room above the 1 rad/s of the turns for slip [rad/s]
  double rotate_in_place_rad = 0.9; ///< turn on the spot above this bearing error [rad]
  double control_rate_hz = 30.0;    ///< command rate (the robot's control loop) [Hz]

  std::vector<std::string> validate() const;
};

class ScriptedDriver {
 public:
  /// Throws std::invalid_argument for invalid params or fewer than 2 waypoints.
  ScriptedDriver(const ScriptedDriveParams& params, std::vector<geometry::Vec2> closed_route);
  kinematics::Twist2 update(const geometry::Pose2& T_map_base);
  /// Completed laps of the route.
  int laps() const { return laps_; }

 private:
  ScriptedDriveParams params_;
  std::vector<geometry::Vec2> route_;
  std::size_t index_ = 0;  // closest waypoint so far (progress)
  int laps_ = 0;
};

/// What a lockstep run hands out as it goes. Every callback is optional.
struct RouteObserver {
  std::function<void(const GroundTruth&)> on_step;  ///< after every physics step
  std::function<void(const hal::EncoderSample&)> on_encoders;
  std::function<void(const std::vector<hal::ImuSample>&)> on_imu;
  std::function<void(const std::vector<std::uint8_t>&, time::Time)> on_gnss;
};

struct RouteRunStats {
  double sim_seconds = 0.0;
  std::size_t physics_steps = 0;
  std::size_t encoder_samples = 0;
  std::size_t imu_samples = 0;
  std::size_t gnss_bytes = 0;
  int laps = 0;
};

/// Drives `twin` along `closed_route` for `duration_s` of simulated time in
/// lockstep (as fast as the machine allows): physics at the twin's rate,
/// commands at the control rate, encoders and IMU drained every step, GNSS
/// bytes at 10 Hz, as the robot loop would. No camera is polled.
RouteRunStats run_route(Twin& twin, const kinematics::TrackedKinematics& kinematics,
                        const std::vector<geometry::Vec2>& closed_route, double duration_s,
                        const ScriptedDriveParams& drive, const RouteObserver& observer = {});

}  // namespace we::sim
