#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "robot/geometry/pose.hpp"
#include "robot/hal/camera.hpp"
#include "robot/hal/device_set.hpp"
#include "robot/kinematics/tracked_kinematics.hpp"
#include "robot/sim/chamber_gas.hpp"
#include "robot/sim/contact_monitor.hpp"
#include "robot/sim/scene_renderer.hpp"
#include "robot/sim/sim_faults.hpp"
#include "robot/sim/sim_lift.hpp"
#include "robot/sim/sim_sensors.hpp"
#include "robot/sim/terrain.hpp"
#include "robot/site/site.hpp"

namespace we::sim {

/// Track-ground interaction, the kinematic skid-steer model (Pecka et al.
/// 2017; the paper's Gazebo twin): the tracks slip longitudinally and the
/// instantaneous centres of rotation sit outside the tracks, so the body
/// turns slower than the encoders say and drifts sideways in turns.
/// Defaults are ideal (no slip).
struct SlipParams {
  double icr_factor = 1.0;         ///< effective track separation / b (>= 1; 1.1 to 1.5 on grass)
  double longitudinal_slip = 0.0;  ///< mean slip ratio of each track [0, 0.5)
  double slip_noise = 0.0;         ///< random walk of the slip ratio per sqrt(s)
  double lateral_gain = 0.0;       ///< sideways drift vy = gain * vx * wz [s]
  /// Extra slip ratio per rad/s of commanded turn rate: skid steering scrubs
  /// the tracks sideways, so a tighter turn slips more [s/rad].
  double turn_slip_per_rps = 0.0;

  std::vector<std::string> validate() const;
};

/// An RGB-D camera of the twin: what the config says plus its true mounting.
struct SimCameraParams {
  std::string name;      ///< "target", "terrain"
  std::string frame_id;  ///< its optical frame in the frames tree
  hal::CameraIntrinsics intrinsics;
  geometry::Isometry3 T_base_camera = geometry::Isometry3::Identity();  ///< optical frame
};

/// How far the twin's true geometry lies from the calibration the core
/// reads (config frames, kinematics, the site file): 1 sigma, drawn per seed
/// from its own stream and cut at 3 sigma, so that no benchmark runs on a
/// robot built exactly to its drawings. Defaults: none.
struct CalibrationErrorParams {
  double antenna_sigma_m = 0.0;            ///< each antenna's phase centre, per axis [m]
  double imu_mount_sigma_deg = 0.0;        ///< the IMU's mounting rotation, per axis [deg]
  double camera_position_sigma_m = 0.0;    ///< each camera's mounting, per axis [m]
  double camera_rotation_sigma_deg = 0.0;  ///< [deg]
  double track_separation_sigma = 0.0;     ///< relative [1]
  double sprocket_radius_sigma = 0.0;      ///< relative [1]
  double tcp_offset_sigma_m = 0.0;         ///< the chamber's mounting ahead of base_link [m]
  double collar_diameter_sigma_m = 0.0;    ///< each collar's inner diameter [m]
  double collar_height_sigma_m = 0.0;      ///< each collar's rim height [m]

  std::vector<std::string> validate() const;
};

/// Settings of the digital twin: a tracked vehicle on the site's terrain.
struct TwinParams {
  std::uint64_t seed = 1;               ///< every random draw comes from this seed
  double physics_rate_hz = 250.0;       ///< integration rate of the vehicle [Hz]
  double motor_time_constant_s = 0.15;  ///< first-order motor speed response [s]
  double encoder_rate_hz = 50.0;        ///< motor controller report rate [Hz]
  int encoder_counts_per_rev = 4096;    ///< quadrature counts per motor revolution
  double encoder_rpm_noise = 1.0;       ///< white noise on reported r/min, 1 sigma [r/min]
  double drive_watchdog_s = 0.5;        ///< controller stops motors without commands [s]
  /// The motor controller runs open loop (its command is a share of the
  /// supply, scaled to r/min at no load), so the ground's resistance pulls
  /// the motors below their set-point: this fraction on firm level ground,
  /// times the ground zone's slip factor on soft ground [1].
  double motor_load_droop = 0.0;
  /// Extra fraction lost per unit of uphill grade (sin of the slope along
  /// the direction of travel) [1].
  double motor_grade_droop = 0.0;
  double battery_capacity_ah = 35.0;      ///< [Ah]
  double battery_full_v = 29.4;           ///< 7S Li-ion open-circuit voltage when full [V]
  double battery_empty_v = 21.0;          ///< open-circuit voltage when empty [V]
  double battery_internal_ohm = 0.05;     ///< [ohm]
  double idle_current_a = 6.5;            ///< computers, analyzers, sensors, router [A]
  double drive_current_a_per_mps = 20.0;  ///< extra current per m/s of mean track speed [A s/m]
  double initial_state_of_charge = 1.0;   ///< [0, 1]
  SlipParams slip;
  TerrainParams terrain;
  double body_length_m = 0.90;  ///< true chassis outline for contacts, centred on base_link [m]
  double body_width_m = 0.70;
  double track_length_m = 0.80;  ///< ground contact length of each track [m]
  std::vector<SimCameraParams> cameras;
  CameraNoiseParams camera_noise;
  SimLiftParams lift;
  ChamberGasParams gas;
  ImuSimParams imu;
  GnssSimParams gnss;
  double tcp_offset_x_m = 0.60;  ///< chamber centre ahead of base_link (true mounting) [m]
  double seal_radius_m =
      0.070;  ///< the collar's spherical profile seals up to this radial error [m]
  double gimbal_compliance_rad = 0.087;  ///< collar tilt the two-cable gimbal absorbs (5 deg) [rad]
  double chamber_height_m = 0.25;        ///< gimbal pivot above the chamber rim [m]
  /// Chance that a seating on a collar leaks although it is centred (a reed
  /// stem under the rim): the chamber then exchanges air with the outside
  /// until it is lifted. Drawn per seating from its own stream of the seed [-].
  double seat_leak_probability = 0.0;
  /// The true collars lie this far from where the site file (the survey)
  /// puts them, per axis, 1 sigma, drawn per ring from its own stream of the
  /// seed: an RTK pole survey is good to 1-2 cm, a tape in a lab to a few
  /// millimetres. The robot only knows the survey [m].
  double ring_survey_sigma_m = 0.0;
  CalibrationErrorParams calibration;

  std::vector<std::string> validate() const;
};

/// What really happened in the twin. Only tests and benchmarks read it; the
/// robot core sees the simulated sensors alone.
struct GroundTruth {
  time::Time stamp{0};
  geometry::Pose2 T_map_base;  ///< true pose projected on the plane [m, rad]
  double z_m = 0.0;            ///< base_link height above the datum [m]
  double roll_rad = 0.0;       ///< from the terrain under the tracks (REP-103 ZYX)
  double pitch_rad = 0.0;
  kinematics::Twist2 twist;     ///< true body twist [m/s, rad/s]
  double distance_m = 0.0;      ///< path length driven so far [m]
  double left_motor_rpm = 0.0;  ///< true motor speeds [r/min]
  double right_motor_rpm = 0.0;
  double lift_carriage_mm = 0.0;  ///< below the top switch
  bool chamber_resting = false;
  bool chamber_sealed = false;
  int nearest_ring = -1;            ///< index into the world's rings
  double tcp_radial_error_m = 0.0;  ///< chamber centre to nearest ring centre, in the plane
  double vy = 0.0;                  ///< true sideways drift [m/s]
  geometry::Vec3 gyro_bias = geometry::Vec3::Zero();  ///< the IMU's true bias [rad/s]
  double slip_left = 0.0;                             ///< slip ratio of each track at the last step
  double slip_right = 0.0;
  const site::GroundZone* ground_zone = nullptr;  ///< soft or wet zone under base_link
  int collisions = 0;                             ///< obstacle and collar contacts so far
  int no_go_entries = 0;                          ///< no-go zone entries and boundary exits so far
  geometry::Vec2 p_map_chamber = geometry::Vec2::Zero();  ///< chamber rim centre (gimbal) [m]
  double chamber_rim_z_m = 0.0;                           ///< its height [m]
  double energy_used_wh = 0.0;  ///< drawn from the battery so far (terminal voltage x current) [Wh]

  /// The full 3D pose T_map_base.
  geometry::Isometry3 T_map_base_3d() const;
};

/// The digital twin as a hal::DeviceSet: stepped on the robot loop at
/// physics_rate_hz, deterministic for a seed.
class Twin final : public hal::DeviceSet {
 public:
  /// `vehicle` is the true chassis geometry (it may differ from what the
  /// core is configured with, to model calibration error). Throws
  /// std::invalid_argument for invalid params.
  Twin(const TwinParams& params, const kinematics::TrackedKinematicsParams& vehicle,
       const geometry::Pose2& T_map_base_start, const site::Site& world = {});
  ~Twin() override;

  hal::DriveController& drive() override;
  hal::Battery& battery() override;
  hal::LiftLink* lift() override { return lift_.get(); }
  hal::Imu* imu() override { return imu_.get(); }
  hal::GnssReceiver* gnss() override { return gnss_.get(); }
  std::vector<hal::Analyzer*> analyzers() override { return {&gas_->li7810(), &gas_->li7820()}; }
  std::vector<hal::RgbdCamera*> cameras() override;
  bool simulated() const override { return true; }
  double step_rate_hz() const override { return params_.physics_rate_hz; }
  void step(time::Time now) override;

  const GroundTruth& ground_truth() const { return truth_; }
  /// The twin as it was built: the params and the vehicle with the
  /// calibration draw applied (ground truth, for tests and benchmarks).
  const TwinParams& true_params() const { return params_; }
  const kinematics::TrackedKinematicsParams& true_vehicle() const { return vehicle_params_; }

  /// The world as it truly is: the site with its rings where they truly lie

  /// (ring_survey_sigma_m from the site file's survey). For grading only.

  const site::Site& world() const { return world_; }
  /// The ring of that name where it truly lies; null when the world has none.
  const site::Ring* true_ring(const std::string& name) const;
  /// Test access to inject lift faults and read the true chamber state.
  SimLift& sim_lift() { return *lift_; }
  /// The device faults in force from the next step on (fault injection).
  TwinFaults& faults() { return faults_; }
  /// The next `n` seatings on a collar leak (vegetation under the rim),
  /// whatever seat_leak_probability draws.
  void leak_next_seatings(int n) { forced_leaks_ = n; }
  const ChamberGas& chamber_gas() const { return *gas_; }
  const Terrain& terrain() const { return *terrain_; }
  /// Contacts since the last call, oldest first (kept up to 1000).
  std::vector<ContactEvent> take_contacts();
  /// Moves the robot (ground truth) for test set-ups; the core is not told.
  void teleport(const geometry::Pose2& T_map_base);
  /// Puts an obstacle into the world (a post dropped on the path); the core
  /// is not told: it collides, blocks and is rendered like the site's own.
  void add_obstacle(const site::Obstacle& obstacle);

 private:
  class Drive;
  class SimBattery;
  class SimCamera;
  void draw_calibration();
  void render(const SimCameraParams& camera, std::mt19937_64& rng, hal::RgbdFrame& out);
  void integrate(double dt, time::Time now);
  /// `dt` > 0: the tracks sink into soft ground over time; 0: at once (set-up).
  void settle_on_terrain(double dt = 0.0);
  /// Where the chamber hangs now (ground truth); returns the gimbal pivot in map.
  geometry::Vec3 locate_chamber();
  void step_chamber(double dt, time::Time now);

  TwinParams params_;
  kinematics::TrackedKinematicsParams vehicle_params_;
  kinematics::TrackedKinematics vehicle_;
  std::mt19937_64 rng_;
  std::mt19937_64 leak_rng_;  // seatings' leaks only, so the other streams stay as they were
  int forced_leaks_ = 0;
  TwinFaults faults_;
  bool seated_ = false;      // the rim rests on a collar
  bool seat_leaks_ = false;  // ... and this seating leaks
  std::unique_ptr<Drive> drive_;
  std::unique_ptr<SimBattery> battery_;
  std::unique_ptr<SimLift> lift_;
  std::unique_ptr<ChamberGas> gas_;
  std::unique_ptr<SimImu> imu_;
  std::unique_ptr<SimGnss> gnss_;
  std::unique_ptr<Terrain> terrain_;
  std::unique_ptr<ContactMonitor> contacts_;
  std::vector<ContactEvent> contact_log_;
  std::unique_ptr<SceneRenderer> renderer_;  // built on the first capture
  std::vector<std::unique_ptr<SimCamera>> cameras_;
  double roll_rate_ = 0.0;
  double pitch_rate_ = 0.0;
  double slip_l_ = 0.0;
  double slip_r_ = 0.0;
  double vy_ = 0.0;
  double ax_ = 0.0;
  double ay_ = 0.0;
  double vz_ = 0.0, az_ = 0.0;  // heave: vertical speed and acceleration [m/s, m/s^2]
  double sink_m_ = 0.0;         // how far the tracks have sunk into soft ground [m]
  double sink_rate_ = 0.0;      // [m/s]
  double soft_ = 1.0;           // the slip factor the tracks have settled to [1]
  bool heave_started_ = false;
  site::Site world_;
  GroundTruth truth_;
  std::optional<time::Time> last_step_;
  time::Time next_encoder_{0};
  double left_rev_ = 0.0;  // motor shaft revolutions
  double right_rev_ = 0.0;
  std::int64_t last_left_count_ = 0;
  std::int64_t last_right_count_ = 0;
  time::Time last_encoder_stamp_{0};
  double charge_used_ah_ = 0.0;
  double current_a_ = 0.0;
};

}  // namespace we::sim
