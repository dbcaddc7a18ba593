#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "robot/geometry/geodesy.hpp"
#include "robot/hal/drive.hpp"
#include "robot/hal/drivers/gnss_decoder.hpp"
#include "robot/hal/imu.hpp"
#include "robot/kinematics/tracked_kinematics.hpp"
#include "robot/localization/attitude_filter.hpp"
#include "robot/localization/odometry_3d.hpp"
#include "robot/localization/position_ukf.hpp"
#include "robot/localization/velocity_ukf.hpp"

namespace we::runtime {

struct LocalizationParams {
  localization::VelocityUkfParams velocity;
  localization::PositionUkfParams position;
  /// Roll and pitch from the raw IMU samples with the body's own
  /// acceleration taken out (the robot's AHRS); `device_attitude` uses the
  /// IMU's own orientation instead (a device with a trusted AHRS).
  localization::AttitudeFilterParams attitude;
  bool device_attitude = false;
  /// The encoder speed's rate of change, as the body's acceleration along
  /// the track for the attitude filter, is smoothed over this [s].
  double encoder_accel_tau_s = 0.1;
  /// The receiver's latency from an epoch's time of validity to its first
  /// byte, measured once against its PPS (u-blox gives no figure): the
  /// smallest delay seen is this plus the clocks' offset [s].
  double gnss_latency_s = 0.05;
  double output_rate_hz = 20.0;  ///< position UKF output (the frames tree, control, telemetry)
  double twist_rate_hz = 250.0;  ///< velocity UKF twist and AHRS attitude into the position UKF
                                 ///< (every IMU sample: a held twist lags the yaw in turns)
  /// The same while the robot stands still: no encoder count has changed for
  /// stationary_after_s and the velocity UKF's twist is below the two limits.
  /// A held zero twist is exact then, and a closure stands for minutes, so
  /// the 250 Hz updates would only repeat themselves (and the 250 Hz
  /// twists are strongly correlated: each fused as independent is
  /// over-confident) [Hz].
  double stationary_twist_rate_hz = 10.0;
  double stationary_after_s = 0.5;            ///< counts unchanged this long: standing [s]
  double stationary_max_speed_mps = 0.01;     ///< |v| of the velocity UKF below this [m/s]
  double stationary_max_yaw_rate_rps = 0.02;  ///< |w| of the velocity UKF below this [rad/s]
  /// The accelerometer's full scale (PhidgetSpatial 1044: +-8 g). A sample
  /// at it is clipped, not a measurement: both UKFs use its gyro alone [m/s^2].
  double accel_range_mps2 = 8.0 * localization::kStandardGravity;
  /// Rings registered by perception correct the map pose: they are
  /// surveyed landmarks (the paper's recovery "using computer-vision
  /// feedback"). Indoors, with odometry alone, they bound the drift.
  struct RingLandmarks {
    bool enabled = true;
    /// The survey (an RTK pole: 1-2 cm) and the registration, per axis [m].
    double sigma_m = 0.015;
    /// The odometry that carries a sighting from its capture to the fusion,
    /// per metre driven in between [m/m].
    double sigma_per_m = 0.02;
  } ring_landmarks;

  std::vector<std::string> validate() const;
};

/// The robot's localization, sensor bytes in, pose out (DESIGN.md section 4;
/// the paper's two UKFs): encoders -> forward kinematics -> velocity UKF
/// (with the IMU) -> 3D odometry (odom -> base_link) and the position UKF
/// (with the attitude and the RTK fix) -> map -> base_link. Roll and pitch
/// come from the robot's own attitude filter on the raw IMU samples, the
/// body's acceleration (from the twist) taken out.
///
/// GNSS epochs are stamped with their time of validity: the receiver's GPS
/// time of week mapped onto the robot clock by the smallest arrival delay
/// seen so far less the receiver's calibrated latency (jitter does not push
/// stamps late).
class LocalizationPipeline {
 public:
  /// `T_map_base0` is where the robot starts (the site's start pose).
  LocalizationPipeline(const LocalizationParams& params,
                       const kinematics::TrackedKinematics& kinematics,
                       const geometry::Wgs84& datum, const geometry::Isometry3& T_map_base0);

  void on_encoders(const hal::EncoderSample& s);
  void on_imu(const std::vector<hal::ImuSample>& samples);
  /// Decoded messages that arrived at `arrival` on the robot clock.
  void on_gnss(const std::vector<hal::drivers::GnssMessage>& messages, time::Time arrival);
  /// A surveyed ring seen at `p_odom_ring` (through odom at its capture, when
  /// base_link was at `T_odom_base_capture`). It is carried by the odometry
  /// to the newest IMU sample and fused there: no rewind of the position
  /// UKF, and the odometry of a fraction of a second adds little (its error
  /// goes into the sigma). Nothing happens when ring_landmarks is off or no
  /// IMU sample has come yet.
  void on_ring_landmark(const geometry::Vec3& p_odom_ring,
                        const geometry::Isometry3& T_odom_base_capture,
                        const geometry::Vec2& p_map_survey);

  localization::PositionUkf::Estimate estimate(time::Time now) { return position_.estimate(now); }
  /// odom -> base_link: the velocity UKF's twist integrated in 3D.
  geometry::Isometry3 T_odom_base() const { return odometry_.pose(); }
  /// Encoder odometry alone, integrated in the plane (the paper's "kinematics").
  const geometry::Pose2& T_map_base_kinematics() const { return kinematic_pose_; }
  /// The latest RTK epoch as given to the filter.
  const std::optional<localization::GnssFix>& last_fix() const { return last_fix_; }
  const localization::PositionUkf& position_ukf() const { return position_; }
  const std::optional<hal::ImuSample>& last_imu() const { return last_imu_; }
  const kinematics::Twist2& encoder_twist() const { return encoder_twist_; }
  localization::VelocityUkf::Twist velocity_twist(time::Time now) const {
    return velocity_.twist(now);
  }
  double odometry_distance_m() const { return distance_m_; }
  /// IMU samples whose accelerometer was at its full scale (gyro used alone).
  std::size_t clipped_accelerometer_samples() const { return clipped_accel_; }
  /// Mean wall time of one position-UKF measurement (predict + update,
  /// replays included) so far [us].
  double position_update_us() const { return updates_ ? update_ns_ / 1e3 / updates_ : 0.0; }
  /// Measurements given to the position UKF so far (twists, attitudes,
  /// fixes, landmarks).
  std::size_t position_updates() const { return updates_; }
  /// Standing still (the twist goes in at stationary_twist_rate_hz).
  bool stationary() const { return stationary_; }

 private:
  void emit_fix(const hal::drivers::UbxNavPvt& pvt, const hal::drivers::UbxRelPosNed* rel);

  LocalizationParams params_;
  kinematics::TrackedKinematics kinematics_;
  geometry::LocalTangentPlane ltp_;
  localization::VelocityUkf velocity_;
  localization::PositionUkf position_;
  localization::Odometry3d odometry_;
  geometry::Pose2 kinematic_pose_;
  kinematics::Twist2 encoder_twist_;
  double encoder_accel_ = 0.0;  // d(vx)/dt of the encoders, smoothed [m/s^2]
  localization::AttitudeFilter attitude_;
  std::int64_t gnss_latency_ns_;
  double distance_m_ = 0.0;
  std::optional<hal::EncoderSample> last_encoders_;
  std::optional<hal::ImuSample> last_imu_;
  time::Time twist_period_;
  time::Time stationary_period_;
  time::Time stationary_after_;                   // params_.stationary_after_s
  std::optional<time::Time> counts_still_since_;  // encoder counts unchanged from then
  bool stationary_ = false;
  time::Time last_twist_out_{std::numeric_limits<std::int64_t>::min() / 2};
  std::optional<hal::drivers::UbxNavPvt> pending_pvt_;
  std::optional<std::int64_t> itow_offset_ns_;  // robot clock minus GPS time of week
  std::optional<localization::GnssFix> last_fix_;
  std::int64_t last_itow_ms_ = -1;
  double update_ns_ = 0.0;
  std::size_t updates_ = 0;
  std::size_t clipped_accel_ = 0;
};

}  // namespace we::runtime
