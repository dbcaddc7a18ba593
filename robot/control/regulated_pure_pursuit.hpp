#pragma once

#include <string>
#include <vector>

#include "robot/geometry/pose.hpp"
#include "robot/kinematics/tracked_kinematics.hpp"
#include "robot/mapping/footprint_checker.hpp"
#include "robot/planning/path.hpp"

namespace we::control {

/// Regulated Pure Pursuit as in Nav2 (Macenski et al., arXiv 2305.20026;
/// nav2_regulated_pure_pursuit_controller) with the paper's values: a
/// lookahead of 1.5 s of travel, 0.20 m/s, rotate to heading at 45 deg.
/// Distances [m], speeds [m/s], rates [rad/s].
struct RegulatedPurePursuitParams {
  double desired_speed_mps = 0.20;  ///< paper
  double lookahead_time_s = 1.5;    ///< paper: L = |v| * this, clamped to the two below
  double min_lookahead_m = 0.20;    ///< Nav2 0.3: a shorter chord cuts the 0.2-0.3 m turns less
  double max_lookahead_m = 0.90;    ///< Nav2
  double rotate_to_heading_angle_rad = 0.785;  ///< paper: pivot when the carrot is 45 deg off
  double rotate_to_heading_rate_rps = 1.0;     ///< pivot rate (Nav2 1.8; a 60 kg tracked base)
  double rotate_exit_fraction = 0.5;  ///< stop pivoting below this fraction of the angle above
  double rotate_gain = 2.0;           ///< pivot rate per rad of error near the end [1/s]
  double max_yaw_rate_rps = 1.0;
  double max_linear_accel_mps2 = 0.4;
  double max_angular_accel_rps2 = 3.2;    ///< Nav2
  double regulated_min_radius_m = 0.90;   ///< Nav2: slow down on arcs tighter than this
  double regulated_min_speed_mps = 0.05;  ///< regulation never goes below this
  double cost_scaling_dist_m = 0.30;      ///< slow down when the body is closer than this to lethal
  double cost_scaling_gain = 1.0;
  double approach_scaling_dist_m = 0.30;  ///< slow down over the last this of a segment
  double min_approach_speed_mps = 0.05;
  double goal_tolerance_m = 0.05;         ///< the goal position counts as reached inside this
  double goal_yaw_tolerance_rad = 0.035;  ///< the final heading (2 deg)
  double cusp_tolerance_m = 0.05;         ///< a change of direction counts as reached inside this
  double collision_lookahead_s = 1.0;     ///< the commanded arc is checked this far ahead [s]
  bool use_curvature_regulation = true;
  bool use_cost_regulation = true;

  std::vector<std::string> validate() const;
};

enum class RppState {
  kIdle,            ///< no path
  kFollowing,       ///< pure pursuit along the path
  kRotatingToPath,  ///< pivoting towards the carrot (it was 45 deg or more off)
  kRotatingToGoal,  ///< at the goal position, pivoting to the goal heading
  kReached,         ///< at the goal, heading included; motors zero
  kBlocked,         ///< the commanded motion would collide within the look-ahead; stopped
};
const char* to_string(RppState s);

struct RppOutput {
  kinematics::Twist2 cmd;
  RppState state = RppState::kIdle;
  geometry::Vec2 carrot = geometry::Vec2::Zero();  ///< map [m]
  double lookahead_m = 0.0;
  double distance_left_m = 0.0;   ///< along the path from the closest point to the end [m]
  double tracking_error_m = 0.0;  ///< distance from the path [m]
  bool reverse = false;           ///< the current segment is driven backwards
};

/// Follows a planned path (map frame, with the planner's direction flags).
/// The path is split at every change of direction; each segment is followed
/// to its end, where the robot stops and drives the next one the other way.
class RegulatedPurePursuit {
 public:
  /// Throws std::invalid_argument for invalid params.
  explicit RegulatedPurePursuit(const RegulatedPurePursuitParams& params);

  /// Starts following `path` (at least one pose); the costmap checker (may be
  /// null: no cost regulation, no collision look-ahead) must outlive its use.
  void set_path(planning::Path path);
  void set_checker(const mapping::FootprintChecker* checker) { checker_ = checker; }
  void clear();
  /// One control step for the pose estimate T_map_base, `dt` [s] since the last.
  RppOutput compute(const geometry::Pose2& T_map_base, double dt);

  const planning::Path& path() const { return path_; }
  const RegulatedPurePursuitParams& params() const { return params_; }

 private:
  struct Segment {
    std::size_t begin;
    std::size_t end;  // inclusive
    bool reverse;
  };
  RppOutput stop(RppOutput out, RppState state);
  double remaining_length(std::size_t index, double t) const;
  bool arc_collides(const geometry::Pose2& pose, double v, double w, double duration_s) const;

  RegulatedPurePursuitParams params_;
  const mapping::FootprintChecker* checker_ = nullptr;
  planning::Path path_;
  std::vector<double> s_;  // arc length at each pose [m]
  std::vector<Segment> segments_;
  std::size_t segment_ = 0;
  std::size_t progress_ = 0;  // index of the path piece (progress_, progress_ + 1) closest
  bool rotating_to_path_ = false;
  bool rotating_to_goal_ = false;
  bool reached_ = false;
  double v_prev_ = 0.0;
  double w_prev_ = 0.0;
};

}  // namespace we::control
