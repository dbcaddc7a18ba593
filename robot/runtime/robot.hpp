#pragma once

#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "robot/control/velocity_loop.hpp"
#include "robot/control/waypoint_follower.hpp"
#include "robot/gas/flux.hpp"
#include "robot/geometry/frames_tree.hpp"
#include "robot/geometry/geodesy.hpp"
#include "robot/hal/camera.hpp"
#include "robot/hal/device_set.hpp"
#include "robot/hal/drivers/gnss_decoder.hpp"
#include "robot/kinematics/tracked_kinematics.hpp"
#include "robot/lift/lift_controller.hpp"
#include "robot/mapping/costmap.hpp"
#include "robot/navigation/navigator.hpp"
#include "robot/navigation/planning_service.hpp"
#include "robot/runtime/localization_pipeline.hpp"
#include "robot/runtime/ring_perception.hpp"
#include "robot/runtime/robot_handle.hpp"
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
  double gnss_hz = 10.0;       ///< GNSS byte intake (the receiver sends 5 Hz) [Hz]
};

/// The sampling cycle at a ring (DESIGN.md section 6 step 5).
struct SamplingParams {
  double closure_s = 300.0;  ///< chamber closed this long (the paper's five minutes) [s]
  double max_tcp_ring_distance_m =
      0.25;  ///< a ring must be this close under the chamber to start [m]
  gas::Chamber
      chamber;  ///< the robot's chamber: area, volume, and P and T until sensors report them
  gas::FluxParams flux;      ///< dead band, crop, model choice
  double gas_poll_hz = 2.0;  ///< analyzer intake (they report at 1 Hz) [Hz]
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
  bool demo_on_start = true;             ///< drive the demo route when nothing else runs
  double teleop_timeout_s = 0.5;         ///< dead-man: stop without a fresh teleop twist [s]
  double max_teleop_speed_mps = 0.5;     ///< teleop speed limit [m/s]
  double max_teleop_yaw_rate_rps = 1.0;  ///< teleop yaw-rate limit [rad/s]
  mapping::Footprint footprint;          ///< chassis outline for collision checks
  mapping::CostmapParams costmap;        ///< the site costmap built at start-up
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
  void on_perception(time::Time now);
  void publish(const RingObservation& o, time::Time now);
  navigation::NavInputs navigation_inputs(time::Time now) const;
  void start_navigation(const NavigateTo& cmd, time::Time now);
  void rebuild_costmap(time::Time now);
  void publish_navigation_path();
  void start_sampling(const Sample& s, time::Time now);
  void step_sampling(time::Time now);
  void finish_closure(time::Time now);
  void abort_sampling(const std::string& why, time::Time now);
  void apply(const Command& command, time::Time now);
  void set_mode(RobotMode mode, time::Time now, const std::string& why);
  void emit(EventLevel level, std::string kind, std::string message, time::Time now);
  void offer(Record record);
  /// The current sampling run's visit row with `status`.
  VisitRecord visit_record(const char* status, bool final, std::string message) const;
  void on_storage_health(const SinkHealth& health, time::Time now);
  geometry::Isometry3 T_map_base() const;

  RobotParams params_;
  site::Site site_;
  std::unique_ptr<hal::DeviceSet> devices_;
  time::Clock& clock_;
  RecordSink* sink_;
  kinematics::TrackedKinematics kinematics_;
  geometry::LocalTangentPlane ltp_;
  LocalizationPipeline localization_;  // loop thread only
  geometry::FramesTree frames_;
  time::PeriodicExecutor executor_;
  std::shared_ptr<RobotShared> shared_;
  std::shared_ptr<const mapping::Costmap> costmap_;
  std::optional<control::WaypointFollower> demo_;
  control::VelocityLoop velocity_loop_;
  // The planning worker outlives the navigator that queues work on it.
  std::unique_ptr<navigation::PlanningService> planning_;
  std::unique_ptr<navigation::Navigator> navigator_;
  std::thread thread_;

  // Loop state (loop thread only).
  RobotMode mode_ = RobotMode::kIdle;
  kinematics::Twist2 twist_;  // measured by the encoders
  std::optional<hal::EncoderSample> last_encoders_;
  hal::BatterySample battery_;
  kinematics::TrackRpm rpm_cmd_;
  kinematics::Twist2 teleop_twist_;
  time::Time teleop_stamp_{0};
  std::uint64_t telemetry_seq_ = 0;
  std::uint64_t records_dropped_ = 0;
  std::uint64_t drops_reported_ = 0;
  bool storage_ok_ = true;  // the sink's health at the last telemetry tick
  std::optional<lift::LiftController> lift_;
  hal::drivers::GnssDecoder gnss_decoder_;
  std::optional<hal::drivers::UbxNavPvt> last_pvt_;
  std::optional<hal::drivers::UbxRelPosNed> last_relpos_;
  std::size_t localization_restarts_ = 0;  // the position UKF's reinitialisations reported so far
  std::optional<hal::ImuSample> last_imu_;
  std::optional<localization::PositionUkf::Estimate> estimate_;
  bool lift_wait_reported_ = false;

  // The sampling cycle in progress (loop thread only).
  struct SamplingRun {
    enum class Phase { kLowering, kClosure, kRaising } phase = Phase::kLowering;
    std::string ring;
    std::string run_key;
    std::string visit_key;
    double tcp_error_m = 0.0;
    std::optional<time::Time> contact;
    struct Point {
      double t, co2, ch4, n2o, h2o;
    };
    /// Every analyzer record of the closure; a gas an analyzer does not
    /// measure is NaN, so each record carries its own analyzer's H2O.
    std::vector<Point> samples;
  };
  std::optional<SamplingRun> sampling_;

  // Ring perception (the estimate runs on its worker; the rest on the loop).
  std::unique_ptr<RingPerception> perception_;
  hal::RgbdCamera* perception_camera_ = nullptr;
  std::string perception_frame_;  // the camera's optical frame in frames_
  hal::CameraIntrinsics perception_intrinsics_;
  std::optional<RingObservation> last_observation_;
  std::uint64_t visits_ = 0;

  // Navigation (loop thread only).
  std::vector<navigation::RingSighting> sightings_;  // since the navigator's last update
  std::vector<AddObstacle> obstacles_;               // the costmap's run-time layer
  std::uint64_t costmap_generation_ = 0;             // the newest rebuild asked for
  std::uint64_t published_path_seq_ = 0;
  time::Time last_control_{0};
};

}  // namespace we::runtime
