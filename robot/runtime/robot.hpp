#pragma once

#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "robot/control/waypoint_follower.hpp"
#include "robot/gas/flux.hpp"
#include "robot/geometry/frames_tree.hpp"
#include "robot/geometry/geodesy.hpp"
#include "robot/hal/camera.hpp"
#include "robot/hal/device_set.hpp"
#include "robot/kinematics/tracked_kinematics.hpp"
#include "robot/lift/lift_controller.hpp"
#include "robot/mapping/costmap.hpp"
#include "robot/mission/mission_executive.hpp"
#include "robot/navigation/navigator.hpp"
#include "robot/navigation/planning_service.hpp"
#include "robot/runtime/localization_pipeline.hpp"
#include "robot/runtime/motion_output.hpp"
#include "robot/runtime/outbox.hpp"
#include "robot/runtime/ring_perception.hpp"
#include "robot/runtime/robot_handle.hpp"
#include "robot/runtime/sampling_cycle.hpp"
#include "robot/runtime/sensor_intake.hpp"
#include "robot/runtime/types.hpp"
#include "robot/site/site.hpp"
#include "robot/time/periodic_executor.hpp"

namespace we::runtime {

/// A static transform from config, e.g. base_link -> gps_main.
struct StaticFrame {
  std::string parent;
  std::string child;
  geometry::Isometry3 T_parent_child = geometry::Isometry3::Identity();
};

/// An RGB-D camera from config: intrinsics and the optical frame it reports in
/// (a child of base_link in `frames`, the calibrated mounting).
struct CameraConfig {
  std::string name;
  std::string frame_id;
  hal::CameraIntrinsics intrinsics;
};

struct LoopRates {
  double encoders_hz = 50.0;   ///< motor controller intake and odometry [Hz]
  double control_hz = 30.0;    ///< controller and mode logic [Hz]
  double telemetry_hz = 20.0;  ///< telemetry publication [Hz]
  double battery_hz = 1.0;     ///< battery monitor [Hz]
  double pose_log_hz = 5.0;    ///< pose rows written to the database [Hz]
  double imu_hz = 250.0;       ///< IMU intake [Hz]
  /// GNSS byte intake (the receiver sends 5 Hz). The bytes are stamped on
  /// arrival and the epoch's time of validity found from the smallest
  /// delay, so the intake runs at the IMU rate: a slower one adds up to its
  /// period to every delay, in phase with the epochs [Hz].
  double gnss_hz = 250.0;

  /// Each within (0, 1000] Hz; named as in config (robot.loop.rates_hz:
  /// "encoders", "imu", ...).
  std::vector<std::string> validate() const;
};

/// Driving by hand (the API's teleop).
struct TeleopParams {
  double timeout_s = 0.5;         ///< dead-man: stop without a fresh teleop twist [s]
  double max_speed_mps = 0.5;     ///< speed limit [m/s]
  double max_yaw_rate_rps = 1.0;  ///< yaw-rate limit [rad/s]

  std::vector<std::string> validate() const;
};

/// The sensors the robot cannot drive without (config `robot.watchdog`).
struct WatchdogParams {
  /// No IMU sample this long: the IMU is lost. Its samples drive the
  /// odometry and the position UKF, so without them the pose stands still
  /// while the tracks move: the robot stops, a mission fails (the chamber is
  /// raised, every sample kept) and motion is refused until samples come
  /// again. 50 samples at the PhidgetSpatial's 250 Hz [s].
  double imu_timeout_s = 0.2;

  std::vector<std::string> validate() const;
};

/// What the robot does while storage cannot write (RecordSink::health).
enum class StorageFaultPolicy {
  kContinue,  ///< go on: science records are held in memory until the disk is back
  kAbort,     ///< stop what runs: abort a closure (chamber up), stop the demo route
};
const char* to_string(StorageFaultPolicy policy);

struct RobotParams {
  kinematics::TrackedKinematicsParams kinematics;
  time::ExecutorParams executor;
  LoopRates rates;
  std::vector<StaticFrame> frames;
  std::vector<CameraConfig> cameras;
  control::WaypointFollowerParams demo;
  bool demo_on_start = true;  ///< drive the demo route when nothing else runs
  TeleopParams teleop;
  WatchdogParams watchdog;
  mapping::Footprint footprint;    ///< chassis outline for collision checks
  mapping::CostmapParams costmap;  ///< the site costmap built at start-up
  lift::LiftParams lift;
  SamplingParams sampling;
  LocalizationParams localization;
  /// Ring perception on the target camera; its collar model is the site's
  /// first ring's (site::collar_geometry).
  RingPerceptionParams perception;
  /// Hybrid-A*, smoothing and staging poses, on the robot's planning worker.
  navigation::PlanningServiceParams planning;
  navigation::NavigatorParams navigation;     ///< RPP, the TCP aligner, replanning
  control::VelocityLoopParams velocity_loop;  ///< per-track PID on the encoder speed
  mission::MissionParams mission;             ///< the executive's timeouts and limits
  StorageFaultPolicy on_storage_fault = StorageFaultPolicy::kContinue;

  std::vector<std::string> validate() const;
};

/// Owns the hal devices and runs the robot loop (DESIGN.md section 4): sensor
/// intake, odometry, control, telemetry and pose logging as periodic tasks on
/// one thread. The loop never waits on disk: records go to a RecordSink.
class Robot {
 public:
  /// Throws std::invalid_argument on invalid params or site. `sink` may be
  /// null (nothing stored) and must outlive the Robot.
  Robot(const RobotParams& params, const site::Site& site, std::unique_ptr<hal::DeviceSet> devices,
        time::Clock& clock, RecordSink* sink);
  ~Robot();
  Robot(const Robot&) = delete;
  Robot& operator=(const Robot&) = delete;

  RobotHandle handle() const;
  /// Runs the loop on its own thread until stop().
  void start();
  /// Stops the loop, zeroes the motors and joins the thread. Idempotent.
  void stop();
  /// Runs the loop in the calling thread for `duration` of loop time (tests,
  /// `simulate`). Must not be mixed with start().
  void run_for(time::Time duration);

  hal::DeviceSet& devices() { return *devices_; }
  const geometry::FramesTree& frames() const { return frames_; }
  const site::Site& site() const { return site_; }
  std::shared_ptr<const mapping::Costmap> costmap() const { return costmap_; }

 private:
  void add_tasks();
  void on_encoders(time::Time now);
  void on_control(time::Time now);
  void on_battery(time::Time now);
  void on_telemetry(time::Time now);
  void on_pose_log(time::Time now);
  void on_gas(time::Time now);
  void on_imu(time::Time now);
  void on_gnss(time::Time now);
  void on_localization(time::Time now);
  void correct_from_ring(const RingObservation& o);
  void on_perception(time::Time now);
  void publish(const RingObservation& o, time::Time now);
  navigation::NavInputs navigation_inputs(time::Time now) const;
  bool begin_navigation(const NavigateTo& cmd, time::Time now, std::string* why);
  void stop_navigation(const std::string& why, time::Time now);
  /// Rebuilds the costmap from the site and the run-time obstacles on the
  /// planning worker; `why` goes into the event.
  void rebuild_costmap(time::Time now, const std::string& why);
  void publish_navigation_path();
  /// Why a closure may not start now ("" when it may).
  std::string closure_refusal() const;
  bool begin_closure(const ClosureStart& closure, time::Time now, std::string* why);
  void start_sampling(const Sample& s, time::Time now);
  void end_standalone_run(const ClosureOutcome& outcome, time::Time now);
  void abort_sampling(const std::string& why, time::Time now);
  void start_mission(const StartMission& cmd, time::Time now);
  void plan_tour(const StartMission& cmd, time::Time now);
  /// Drops an ordering under way (abort, e-stop); false when there is none.
  bool cancel_ordering(const std::string& why, time::Time now);
  void teach_ring(const TeachRing& cmd, time::Time now);
  void edit_site(const EditSite& cmd, time::Time now);
  /// The site changed (taught or edited rings, zones): every reader gets it.
  void publish_site();
  void move_lift(const MoveLift& cmd, time::Time now);
  /// Why nothing may drive now ("" when it may): the IMU lost, the chamber
  /// down or going down, or a lift fault. Homing and raising do not count.
  std::string motion_forbidden() const;
  /// The IMU watchdog (WatchdogParams): on losing the IMU, stop and fail a mission.
  void watch_imu(time::Time now);
  mission::MissionInputs mission_inputs(time::Time now,
                                        std::optional<ClosureOutcome> closure) const;
  MissionTelemetry mission_telemetry(time::Time now) const;
  /// Applies a queued command and reports its outcome to the tracker.
  void apply(std::uint64_t id, const Command& command, time::Time now);
  void apply_command(const Command& command, time::Time now);
  /// A command refused on the loop: a warning event, and (while applying)
  /// the command's outcome.
  void refuse(std::string kind, std::string message, time::Time now);
  void publish_outcome(const CommandOutcome& outcome);
  /// A command other than e-stop and mission control while a mission owns
  /// the robot: refused with an event (teleop silently).
  bool refused_by_mission(const Command& command, time::Time now);
  void set_mode(RobotMode mode, time::Time now, const std::string& why);
  void emit(EventLevel level, std::string kind, std::string message, time::Time now);
  void offer(Record record);
  void on_storage_health(const SinkHealth& health, time::Time now);
  geometry::Isometry3 T_map_base() const;
  /// The receiver reports RTK fixed and the position UKF fused a fix lately.
  bool rtk_fixed() const;

  RobotParams params_;
  site::Site site_;
  std::unique_ptr<hal::DeviceSet> devices_;
  time::Clock& clock_;
  RecordSink* sink_;
  kinematics::TrackedKinematics kinematics_;
  geometry::LocalTangentPlane ltp_;
  LocalizationPipeline localization_;  // loop thread only
  SensorIntake intake_;                // loop thread only
  geometry::FramesTree frames_;
  time::PeriodicExecutor executor_;
  std::shared_ptr<RobotShared> shared_;
  std::shared_ptr<const mapping::Costmap> costmap_;
  std::optional<control::WaypointFollower> demo_;
  MotionOutput motion_;
  // The planning worker outlives the navigator that queues work on it.
  std::unique_ptr<navigation::PlanningService> planning_;
  std::unique_ptr<navigation::Navigator> navigator_;
  std::thread thread_;

  // Loop state (loop thread only).
  RobotMode mode_ = RobotMode::kIdle;
  kinematics::Twist2 teleop_twist_;
  time::Time teleop_stamp_{0};
  std::uint64_t telemetry_seq_ = 0;
  bool storage_ok_ = true;                    // the sink's health at the last telemetry tick
  bool imu_lost_ = false;                     // no IMU sample for watchdog.imu_timeout_s
  std::optional<time::Time> imu_watch_from_;  // the first control tick
  std::optional<lift::LiftController> lift_;
  std::optional<localization::PositionUkf::Estimate> estimate_;

  Outbox outbox_;
  // The sampling cycle (with a lift); a closure a Sample command started
  // belongs to the run `standalone_run_`, one a mission started to the mission.
  std::optional<SamplingCycle> sampling_;
  std::string standalone_run_;
  bool applying_ = false;               // inside apply(): refusals are the outcome
  std::optional<std::string> refusal_;  // the first refusal of the command applied
  // Where (odom) the last closure ended: a navigation from there backs out first.
  std::optional<geometry::Vec2> closure_ended_odom_;
  // The mission executive acts on the robot through plant_ (loop thread only).
  class Plant;
  std::unique_ptr<Plant> plant_;
  std::unique_ptr<mission::MissionExecutive> mission_;
  std::uint64_t runs_started_ = 0;                  // run keys: unique within a process lifetime
  std::int64_t mission_schedule_id_ = 0;            // of the mission running (0: started by hand)
  bool ordering_ = false;                           // a mission's tour is being planned (plan_tour)
  std::optional<mission::TourCosts> planned_tour_;  // for the start_mission plan_tour calls
  std::uint64_t ordering_generation_ = 0;           // a result of an older ordering is dropped

  // Ring perception (the estimate runs on its worker; the rest on the loop).
  std::unique_ptr<RingPerception> perception_;
  hal::RgbdCamera* perception_camera_ = nullptr;
  std::string perception_frame_;  // the camera's optical frame in frames_
  hal::CameraIntrinsics perception_intrinsics_;
  std::uint64_t perception_frames_ = 0;
  std::optional<RingObservation> last_observation_;

  // Navigation (loop thread only).
  std::vector<navigation::RingSighting> sightings_;  // since the navigator's last update
  std::vector<AddObstacle> obstacles_;               // the costmap's run-time layer
  std::uint64_t costmap_generation_ = 0;             // the newest rebuild asked for
  std::uint64_t published_path_seq_ = 0;
  time::Time last_control_{0};
};

}  // namespace we::runtime
