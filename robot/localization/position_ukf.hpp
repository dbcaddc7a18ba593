#pragma once

#include <deque>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "robot/localization/measurements.hpp"
#include "robot/localization/ukf.hpp"

namespace we::localization {

/// The position UKF's settings. Units in the names; chi-square gates at
/// 99.9 % for the measurement's dimension.
struct PositionUkfParams {
  UnscentedParams unscented;
  geometry::Vec3 p_base_gnss_main = geometry::Vec3(-0.30, 0.0, 0.65);  ///< lever arm [m]
  geometry::Vec3 p_base_gnss_aux = geometry::Vec3(0.30, 0.0, 0.65);
  double attitude_sigma_deg = 0.05;  ///< AHRS roll and pitch
  /// The velocity UKF's covariance treats odometry errors as white; slip is
  /// a bias that lasts a whole turn. These widen the twist's linear part so
  /// that RTK can pull the velocity: sigma_vx = floor + k |vx|, sigma_vy =
  /// floor + k |vx wz| [m/s, 1, s].
  double twist_v_sigma_floor_mps = 0.005;
  double twist_vx_sigma_per_mps = 0.3;
  double twist_vy_sigma_per_mps2 = 0.1;
  /// Tracks riding over hummocks lift the body along its own z: the
  /// velocity UKF's vz = 0 is only good to about this [m/s].
  double twist_vz_sigma_mps = 0.1;
  /// The accelerometer's z axis, fused with each twist: PhidgetSpatial
  /// noise (0.0027 m/s^2 a sample) with room for vibration [m/s^2]. It
  /// carries the heave between twists and RTK epochs.
  double accel_sigma_mps2 = 0.02;
  double float_inflation = 3.0;  ///< RTK float: the receiver's accuracies times this
  double min_position_sigma_m = 0.005;
  /// The RTK fix's error correlated over minutes (multipath, atmosphere,
  /// base station): averaging epochs cannot shrink it, so after an RTK-fixed
  /// update the position's covariance keeps at least this, per horizontal
  /// axis and vertically [m].
  double gnss_correlated_sigma_m = 0.011;
  double gnss_correlated_vertical_sigma_m = 0.018;
  double gate_position = 16.27;    ///< chi-square, 3 dof, 99.9 %
  double gate_heading = 10.83;     ///< chi-square, 1 dof, 99.9 %
  double gate_landmark = 13.82;    ///< chi-square, 2 dof, 99.9 %
  double gate_after_outage = 1e4;  ///< wider gate for the first fixes after an outage
  double recovery_window_s = 3.0;  ///< how long after an outage the wider gate holds
  /// No valid fix for this long is an outage (the wide gate follows it);
  /// none accepted for this long, and gnss_ok is false [s].
  double gnss_timeout_s = 1.0;
  /// RTK-fixed epochs turned away by every gate for this long mean the
  /// estimate, not the receiver, is wrong: the filter restarts from the fix [s].
  /// Long enough that a wrong integer fix (held seconds, then float) is
  /// waited out rather than jumped to; a kidnapped robot waits this long.
  double reinit_after_s = 15.0;
  double twist_timeout_s = 0.5;
  double history_s = 1.0;           ///< late measurements up to this old are replayed
  double max_output_step_m = 0.04;  ///< a correction reaches the output at most this per output
  double max_output_step_rad = 0.005;
  double position_random_walk = 0.002;       ///< process noise [m / sqrt(s)]
  double attitude_random_walk = 0.0002;      ///< [rad / sqrt(s)]
  double velocity_random_walk = 0.001;       ///< beyond the acceleration states [m/s / sqrt(s)]
  double rate_random_walk = 0.5;             ///< [rad/s / sqrt(s)]
  double accel_random_walk = 2.0;            ///< [m/s^2 / sqrt(s)]
  double reset_position_sigma_m = 1.0;       ///< after a numerical reset [m]
  double scale_random_walk = 0.005;          ///< odometry scale (slip varies) [1 / sqrt(s)]
  double turn_slip_random_walk = 0.0015;     ///< its growth with the yaw rate [1/(rad/s) / sqrt(s)]
  double lateral_slip_random_walk = 0.0015;  ///< the side-slip gain [s / sqrt(s)]
  double turn_slip_sigma = 0.05;             ///< initial uncertainty of the turn slip [1/(rad/s)]
  double lateral_slip_sigma = 0.1;           ///< initial uncertainty of the side-slip gain [s]

  std::vector<std::string> validate() const;
};

/// The position UKF: the 3D pose in `map` from the velocity UKF's twist with
/// the accelerometer sample of the same instant, the AHRS roll and pitch, and
/// the dual-antenna RTK fix: the main antenna's position through its lever
/// arm, and the moving-base heading (used only when valid and RTK fixed);
/// and surveyed landmarks (rings registered by perception).
///
/// States: robot_localization's 15 (position, roll/pitch/yaw, body velocity,
/// body rates, body acceleration) and three of the tracks' slip, which RTK
/// makes observable and which would otherwise pull the velocity for a whole
/// turn (skid-steer slip, Pentzer et al. 2014; Pecka et al. 2017):
///  - 15, the odometry scale: encoder speed over body speed when driving straight;
///  - 16, the turn slip: the scale's growth with |yaw rate| (both tracks slip
///    more while they skid sideways);
///  - 17, the side-slip gain k: in a turn the body drifts sideways at
///    vy = k vx wz, which the velocity UKF's no-side-slip constraint cannot see.
///
/// Measurements may arrive late (GNSS epochs reach the robot up to 100 ms
/// after their time of validity): the filter keeps `history_s` of
/// measurements with the state after each, rewinds to just before a late
/// one and replays. The output is smoothed: a correction is passed to the
/// output at most `max_output_step_m` per call of estimate(), so the
/// controller never sees a jump when RTK returns after an outage.
class PositionUkf {
 public:
  static constexpr int kStates = 18;
  using State = Eigen::Matrix<double, kStates, 1>;
  using Cov = Eigen::Matrix<double, kStates, kStates>;

  struct Estimate {
    time::Time stamp{0};
    geometry::Isometry3 T_map_base = geometry::Isometry3::Identity();
    geometry::Vec3 v_base = geometry::Vec3::Zero();
    geometry::Vec3 w_base = geometry::Vec3::Zero();
    double position_sigma_m = 0.0;  ///< sqrt of the horizontal covariance trace [m]
    double yaw_sigma_rad = 0.0;
    bool gnss_ok = false;   ///< a fix accepted within gnss_timeout_s
    bool twist_ok = false;  ///< a twist within twist_timeout_s
  };
  struct Stats {
    std::size_t gnss_accepted = 0;
    std::size_t gnss_rejected = 0;  ///< failed the gate
    std::size_t gnss_ignored = 0;   ///< no fix, or no heading to use
    std::size_t headings_accepted = 0;
    std::size_t landmarks_accepted = 0;
    std::size_t landmarks_rejected = 0;  ///< failed the gate
    std::size_t replays = 0;             ///< late measurements that rewound the filter
    std::size_t too_late = 0;            ///< older than the history: dropped
    std::size_t resets = 0;              ///< covariance restarted after a numerical failure
    std::size_t reinitialisations = 0;   ///< restarted from RTK after reinit_after_s of rejections
  };

  /// Throws std::invalid_argument for invalid params.
  PositionUkf(const PositionUkfParams& params, const geometry::Isometry3& T_map_base0,
              double position_sigma_m = 0.5, double yaw_sigma_rad = 0.2);

  /// The velocity UKF's body twist (base_link) with its covariance, and the
  /// accelerometer sample of the same instant (specific force in base_link,
  /// gravity included [m/s^2]) when there is one.
  void add_twist(time::Time stamp, const geometry::Vec3& v, const geometry::Vec3& w,
                 const Eigen::Matrix<double, 6, 6>& cov,
                 const std::optional<geometry::Vec3>& specific_force = std::nullopt);
  void add_attitude(time::Time stamp, double roll, double pitch);
  void add_gnss(const GnssFix& fix);
  /// A surveyed landmark seen from base_link: the pose moves so that the
  /// landmark seen lands on its survey (position and yaw, through the lever
  /// of the sighting). Indoors, without GNSS, this is what bounds the drift.
  void add_landmark(const LandmarkFix& fix);

  /// The smoothed output, predicted to `now` (call it at the output rate, 20 Hz).
  Estimate estimate(time::Time now);
  const Stats& stats() const { return stats_; }
  /// The filter's own state (not smoothed) and covariance at its own time,
  /// for tests and the consistency check of the benchmark.
  const State& state() const { return ukf_.x(); }
  const Cov& covariance() const { return ukf_.P(); }
  time::Time time() const { return t_; }

 private:
  struct TwistMeas {
    geometry::Vec3 v, w;
    Eigen::Matrix<double, 6, 6> cov;
    std::optional<geometry::Vec3> specific_force;
  };
  struct AttitudeMeas {
    double roll, pitch;
  };
  using Measurement = std::variant<TwistMeas, AttitudeMeas, GnssFix, LandmarkFix>;
  struct Entry {
    time::Time stamp;
    Measurement m;
    State x;  // after fusing m
    Cov P;
  };

  void add(time::Time stamp, Measurement m);
  void predict_to(time::Time t);
  void fuse(time::Time stamp, const Measurement& m);
  void fuse_one(time::Time stamp, const Measurement& m);
  Cov initial_covariance(double position_sigma_m, double yaw_sigma_rad) const;
  void fuse_twist(const TwistMeas& t);
  void fuse_gnss(time::Time stamp, const GnssFix& fix);
  void fuse_landmark(const LandmarkFix& fix);
  /// add() for a measurement that corrects the pose (GNSS, a landmark): what
  /// it changes at the filter's present time goes into the output offset,
  /// so the smoothed output never jumps.
  void add_correction(time::Time stamp, Measurement m);
  /// Keeps the position's covariance at least the receiver's correlated error.
  void floor_covariance();
  void reinitialise(const GnssFix& fix);
  /// After a reinitialisation: the history holds the diverged states, so it
  /// restarts with this measurement (true), and nothing is replayed.
  bool restart_history(time::Time stamp, const Measurement& m);

  PositionUkfParams params_;
  Ukf<kStates> ukf_;
  time::Time t_{0};
  bool started_ = false;
  std::deque<Entry> history_;
  std::optional<time::Time> last_gnss_accept_;
  std::optional<time::Time> last_gnss_valid_;  // the last position-valid fix, accepted or not
  std::optional<time::Time> last_twist_;
  std::optional<time::Time> outage_end_;  // the first fix after an outage
  // The first of the RTK-fixed epochs rejected in a row.
  std::optional<time::Time> rejecting_since_;
  Stats stats_;
  bool replaying_ = false;
  bool reinitialised_ = false;
  // Output smoothing: output = filter + offset; the offset decays to zero.
  geometry::Vec3 offset_p_ = geometry::Vec3::Zero();
  double offset_yaw_ = 0.0;
};

/// The process model: pose advanced by the body twist rotated by the
/// attitude (ZYX), twist by the body acceleration, the slip states held.
PositionUkf::State propagate(const PositionUkf::State& x, double dt);

}  // namespace we::localization
