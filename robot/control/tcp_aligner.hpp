#pragma once

#include <string>
#include <vector>

#include "robot/geometry/pose.hpp"
#include "robot/kinematics/tracked_kinematics.hpp"

namespace we::control {

/// The paper's chamber alignment ("Chamber Alignment"): a planar PI law that
/// drives the tool centre point (the chamber's rim centre) over the ring,
/// leaving the final heading free. With dp = p_ring - p_tcp, e_p = |dp| and
/// e_alpha = atan2(dp_y, dp_x) - psi, the paper writes
///   v = K_Pp e_p + K_Ip int e_p,   omega = K_Palpha e_alpha + K_Ialpha int e_alpha
/// and transforms the speeds from the TCP frame to base_link. We run the same
/// PI on the components of the error in the TCP frame, e_x = e_p cos e_alpha
/// (along) and e_y = e_p sin e_alpha (across), and transform the TCP's
/// velocity exactly: v = u_x, omega = u_y / d for a TCP d ahead of the axle.
/// The polar form with a constant K_Palpha turns hardest when the TCP is a
/// millimetre beside the ring (e_alpha -> +-90 deg as e_p -> 0) and does not
/// settle within 3 mm; the Cartesian form moves the TCP straight at the ring
/// (exponentially, from any side, backwards too) and is the same law at
/// small e_alpha with K_Palpha = K_Pacross e_p / d.
struct TcpAlignerParams {
  double kp_along = 0.8;             ///< K_Pp: TCP speed per metre of along error [1/s]
  double ki_along = 0.15;            ///< K_Ip [1/s^2]
  double kp_across = 1.0;            ///< TCP lateral speed per metre of across error [1/s]
  double ki_across = 0.15;           ///< [1/s^2]
  double integral_limit_m_s = 0.02;  ///< |int e| per axis stays below this (anti-windup) [m s]
  double max_speed_mps = 0.08;       ///< base speed limit during alignment [m/s]
  double max_yaw_rate_rps = 0.35;    ///< [rad/s]
  double max_accel_mps2 = 0.25;      ///< [m/s^2]
  double min_speed_mps =
      0.004;                   ///< below this TCP speed the motors stall: command at least it [m/s]
  double tolerance_m = 0.003;  ///< aligned when the predicted TCP is this close [m]
  /// Inside the tolerance the law keeps closing in until this close, for at
  /// most settle_s: stopping where the tolerance is first crossed would
  /// leave the chamber short by about the tolerance on every ring [m].
  double settle_m = 0.001;
  double settle_s = 2.0;         ///< [s]
  double timeout_s = 40.0;       ///< give up after this long [s]
  double tcp_offset_x_m = 0.60;  ///< chamber centre ahead of base_link (the tcp frame) [m]
  /// The chamber hangs plumb from a gimbal on the lift carriage, so on a
  /// slope it lands where the pivot is, not where the tcp frame points
  /// (the paper's gravity-aware contact prediction).
  bool gravity_correction = true;
  double pivot_above_rim_m = 0.25;  ///< gimbal pivot above the chamber rim [m]

  std::vector<std::string> validate() const;
};

enum class AlignState { kIdle, kAligning, kAligned, kTimeout };
const char* to_string(AlignState s);

struct AlignOutput {
  kinematics::Twist2 cmd;
  AlignState state = AlignState::kIdle;
  geometry::Vec2 p_tcp = geometry::Vec2::Zero();  ///< predicted contact point, odom [m]
  double error_m = 0.0;                           ///< |p_ring - p_tcp| [m]
};

/// Runs in the odom frame on the odometry + IMU estimate only: no GNSS
/// correction can jump the robot in its last 45 cm.
class TcpAligner {
 public:
  /// Throws std::invalid_argument for invalid params.
  explicit TcpAligner(const TcpAlignerParams& params);

  /// Starts a new alignment on `p_odom_ring` (horizontal position) whose
  /// collar rim stands `collar_height_m` above the ground.
  void start(const geometry::Vec2& p_odom_ring, double collar_height_m, double now_s);
  /// A better ring position (a fresh perception frame) without restarting.
  void retarget(const geometry::Vec2& p_odom_ring);
  void stop();
  /// One control step at `now_s` with the 3D odometry pose T_odom_base.
  AlignOutput update(const geometry::Isometry3& T_odom_base, double now_s);

  /// Where the chamber would touch down from this pose [m, odom].
  geometry::Vec2 predicted_tcp(const geometry::Isometry3& T_odom_base) const;
  const geometry::Vec2& target() const { return target_; }
  AlignState state() const { return state_; }
  const TcpAlignerParams& params() const { return params_; }

 private:
  TcpAlignerParams params_;
  AlignState state_ = AlignState::kIdle;
  geometry::Vec2 target_ = geometry::Vec2::Zero();
  double collar_height_m_ = 0.05;
  double started_s_ = 0.0;
  double last_s_ = 0.0;
  double within_since_s_ = -1.0;  // first inside the tolerance [s]
  double int_x_ = 0.0;            // integral of the along error [m s]
  double int_y_ = 0.0;            // integral of the across error [m s]
  double v_prev_ = 0.0;
};

}  // namespace we::control
