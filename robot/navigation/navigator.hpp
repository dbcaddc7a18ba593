#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "robot/control/regulated_pure_pursuit.hpp"
#include "robot/control/tcp_aligner.hpp"
#include "robot/navigation/planning_service.hpp"

namespace we::navigation {

/// How the robot goes to a ring on its own (DESIGN.md section 6 steps 3 and
/// 4): Hybrid-A* to the staging pose, Regulated Pure Pursuit along it
/// (replanning when blocked or off the path), then the ring's pose from the
/// target camera and the TCP alignment over it.
struct NavigatorParams {
  control::RegulatedPurePursuitParams rpp;
  control::TcpAlignerParams aligner;
  int max_replans = 4;                    ///< give up after this many replans
  double replan_tracking_error_m = 0.30;  ///< farther from the path than this: replan [m]
  double blocked_replan_after_s = 1.0;    ///< blocked and standing this long: replan [s]
  double timeout_s = 300.0;               ///< a whole navigation, alignment included [s]
  double ring_wait_s = 4.0;       ///< at the staging pose, wait this long for registered frames [s]
  int ring_frames = 3;            ///< registered frames averaged into the target
  double retarget_until_m = 0.0;  ///< fresh frames move the target while the TCP is farther [m]
  double ring_max_offset_m = 0.30;  ///< a frame farther from the survey is not this ring [m]
  /// A start whose footprint touches an obstacle (the robot stands with its
  /// chamber over the collar it just sampled) is first left straight back,
  /// the way the alignment came in, by up to this much [m]; 0 never.
  double backout_max_m = 1.0;
  double backout_speed_mps = 0.10;  ///< reverse speed while backing out [m/s]
  /// How far a navigation that starts where a closure ended backs out
  /// first (NavGoal::back_out_first_m) [m].
  double after_closure_backout_m = 0.30;

  std::vector<std::string> validate() const;
};

enum class NavPhase { kIdle, kBackingOut, kPlanning, kFollowing, kTargeting, kAligning };
const char* to_string(NavPhase p);

enum class NavOutcome {
  kNone,       ///< none yet, or one is running
  kReached,    ///< at the goal pose; for a ring, the TCP over it
  kBlocked,    ///< blocked and every replan failed or the replans ran out
  kNoPath,     ///< no plan to the goal (includes a goal or start in collision)
  kTimeout,    ///< the navigation or the alignment took too long
  kCancelled,  ///< by a command (cancel, teleop, a new goal)
  kEStopped,   ///< the emergency stop
};
const char* to_string(NavOutcome o);

/// Where the TCP alignment's target came from.
enum class Targeting { kNone, kRegistered, kCentroid, kTaught };
const char* to_string(Targeting t);

struct NavGoal {
  std::string ring;                                    ///< "" for a pose goal
  geometry::Vec2 p_map_ring = geometry::Vec2::Zero();  ///< the ring's surveyed position [m]
  double collar_height_m = 0.05;                       ///< its rim above the ground [m]
  geometry::Pose2 pose;                                ///< a pose goal (map) [m, rad]
  bool align = true;  ///< a ring: put the TCP over it after the staging pose
  /// The chamber was just over a collar (a closure ended where the robot
  /// stands): back straight out at least this far before planning, whatever
  /// the map estimate says, so a turn on the spot cannot sweep the chassis
  /// corners (0.57 m) over the collar (0.60 m ahead) [m].
  double back_out_first_m = 0.0;
};

/// A collar the target camera saw, in odom (the frame the alignment runs in).
struct RingSighting {
  std::string ring;
  geometry::Vec2 p_odom = geometry::Vec2::Zero();  ///< [m]
  double stamp_s = 0.0;                            ///< capture [s]
  bool registered = false;                         ///< else the centroid fallback
};

struct NavInputs {
  double now_s = 0.0;
  geometry::Pose2 T_map_base;  ///< the position UKF's estimate
  geometry::Isometry3 T_odom_base = geometry::Isometry3::Identity();  ///< odometry + IMU (3D)
  geometry::Isometry3 T_odom_map = geometry::Isometry3::Identity();
  std::shared_ptr<const mapping::Costmap> costmap;
  std::span<const RingSighting> sightings;  ///< new since the last update
};

struct NavStatus {
  NavPhase phase = NavPhase::kIdle;
  NavOutcome outcome = NavOutcome::kNone;  ///< of the last navigation
  std::string message;
  NavGoal goal;
  bool has_staging = false;
  geometry::Pose2 staging;  ///< the pose planned to [m, rad]
  double distance_left_m = 0.0;
  double eta_s = 0.0;
  int replans = 0;
  std::uint64_t path_seq = 0;  ///< changes with every new path
  double tracking_error_m = 0.0;
  double plan_ms = 0.0;        ///< the last plan, staging and smoothing included
  double path_length_m = 0.0;  ///< of the last plan [m]
  double started_s = 0.0;
  double staging_time_s = -1.0;  ///< start to the staging pose [s]; -1 not yet
  Targeting targeting = Targeting::kNone;
  int target_frames = 0;                                ///< sightings averaged into the target
  geometry::Vec2 target_odom = geometry::Vec2::Zero();  ///< the alignment's target [m, odom]
  double target_set_s = -1.0;                           ///< when the target last moved [s]
  double tcp_error_m = 0.0;                             ///< the estimated TCP to the target [m]
  control::RppState rpp = control::RppState::kIdle;
  control::AlignState align = control::AlignState::kIdle;
};

/// Runs on the robot loop. Planning goes to the PlanningService (its worker
/// thread on the robot); the result is collected on a later update.
class Navigator {
 public:
  /// Level (true: a warning or failure) and text of something worth an event.
  using EventFn = std::function<void(bool warning, const std::string& message)>;

  /// Throws std::invalid_argument for invalid params. `planner` must
  /// outlive the navigator.
  Navigator(const NavigatorParams& params, PlanningService& planner, EventFn on_event);
  ~Navigator();
  Navigator(const Navigator&) = delete;
  Navigator& operator=(const Navigator&) = delete;

  /// Starts a navigation (replacing one that runs, which ends cancelled).
  void start(const NavGoal& goal, const NavInputs& in);
  /// Ends the one that runs with `why`; motors zero from the next update.
  void cancel(NavOutcome why, double now_s, const std::string& message);
  /// One control tick: the twist to command (zero when idle).
  kinematics::Twist2 update(const NavInputs& in);

  bool active() const { return status_.phase != NavPhase::kIdle; }
  const NavStatus& status() const { return status_; }
  /// The path being followed (null before the first plan).
  std::shared_ptr<const planning::Path> path() const { return path_; }
  const NavigatorParams& params() const { return params_; }

 private:
  struct Mailbox {
    std::mutex mutex;
    std::optional<PlanOutcome> outcome;
  };
  void request_plan(const NavInputs& in, const std::string& why);
  void on_plan(PlanOutcome outcome, const NavInputs& in);
  kinematics::Twist2 follow(const NavInputs& in);
  kinematics::Twist2 target(const NavInputs& in);
  kinematics::Twist2 align(const NavInputs& in);
  kinematics::Twist2 back_out(const NavInputs& in);
  /// How far straight back from `start` the footprint is clear of `map`'s
  /// obstacles and padding; 0 when it is clear where it stands, < 0 when no
  /// pose within backout_max_m is (or the way back is blocked).
  double backout_distance(const geometry::Pose2& start,
                          const std::shared_ptr<const mapping::Costmap>& map);
  void begin_alignment(const NavInputs& in);
  void finish(NavOutcome outcome, double now_s, const std::string& message);
  const mapping::FootprintChecker& checker_for(const std::shared_ptr<const mapping::Costmap>& map);
  bool remaining_path_collides() const;

  NavigatorParams params_;
  PlanningService& planner_;
  EventFn on_event_;
  control::RegulatedPurePursuit rpp_;
  control::TcpAligner aligner_;
  NavStatus status_;
  std::shared_ptr<Mailbox> mailbox_ = std::make_shared<Mailbox>();
  std::uint64_t pending_plan_ = 0;
  std::uint64_t path_counter_ = 0;  // path_seq, over every navigation
  std::shared_ptr<const planning::Path> path_;
  std::shared_ptr<const mapping::Costmap> path_map_;  // the map the path was planned on
  std::shared_ptr<const mapping::Costmap> checker_map_;
  std::unique_ptr<mapping::FootprintChecker> checker_;
  std::unique_ptr<mapping::FootprintChecker> strict_checker_;  // no padding: leaving a near-contact
  double last_update_s_ = 0.0;
  double dt_ = 0.0;  // since the previous update [s]
  double blocked_since_s_ = -1.0;
  double last_blocked_event_s_ = -1e9;
  double targeting_since_s_ = 0.0;
  std::vector<RingSighting> seen_;  // of the goal ring, since targeting began
  geometry::Vec2 backout_from_odom_ = geometry::Vec2::Zero();  // where backing out began [m]
  double backout_m_ = 0.0;                                     // how far to go [m]
};

}  // namespace we::navigation
