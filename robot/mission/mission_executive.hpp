#pragma once

#include <optional>
#include <string>

#include "robot/mission/mission.hpp"
#include "robot/navigation/navigator.hpp"

namespace we::mission {

/// What the executive sees of the robot on each tick (the loop builds it
/// from its own estimate and parts; never from the twin's truth).
struct MissionInputs {
  double now_s = 0.0;
  geometry::Pose2 T_map_base;      ///< the position estimate [m, rad]
  bool rtk_fixed = false;          ///< RTK fixed, and fused by the position UKF within its timeout
  double position_sigma_m = 1e9;   ///< horizontal 1 sigma [m]
  double battery_fraction = -1.0;  ///< state of charge [0, 1]; < 0 unknown
  bool perception = false;  ///< ring perception runs (else the taught position is the target)
  // The navigator (the executive's navigation is the only one while it runs).
  bool nav_active = false;
  navigation::NavPhase nav_phase = navigation::NavPhase::kIdle;
  navigation::NavOutcome nav_outcome = navigation::NavOutcome::kNone;
  std::string nav_message;
  navigation::Targeting targeting = navigation::Targeting::kNone;
  double tcp_error_m = 0.0;      ///< estimated TCP to target [m]
  double staging_time_s = -1.0;  ///< of the last navigation [s]
  // The sampling cycle.
  bool closure_active = false;
  std::optional<ClosureOutcome> closure;  ///< the one that just ended, once
};

/// How the executive acts on the robot (the Robot implements it on its
/// loop). A refusal comes back as false with the reason.
class MissionPlant {
 public:
  virtual ~MissionPlant() = default;
  virtual bool navigate_to_ring(const std::string& ring, std::string* why) = 0;
  virtual bool navigate_to_pose(const geometry::Pose2& T_map_goal, std::string* why) = 0;
  /// Motors zero; no-op when nothing navigates.
  virtual void stop_navigation(const std::string& why) = 0;
  virtual bool start_closure(const ClosureStart& closure, std::string* why) = 0;
  /// Ends a running closure with the chamber raised; its samples are kept.
  virtual void abort_closure(const std::string& why) = 0;
  /// The run's state changed (an event and the run's row).
  virtual void run_changed(const MissionRun& run, bool warning) = 0;
  /// A visit's state changed (its row); `final` once it is done, skipped or failed.
  virtual void visit_changed(const MissionRun& run, const RingVisit& visit, bool final,
                             const std::string& message) = 0;
};

/// The paper's workflow as a state machine on the robot loop (DESIGN.md
/// section 6): positioning -> for each ring: navigate to the staging pose,
/// target and align (the navigator), sample (the lift and closure cycle),
/// with a bounded recovery (re-pose and look again) -> return -> done.
/// Every state has a timeout; every transition reaches the plant.
class MissionExecutive {
 public:
  /// Throws std::invalid_argument for invalid params. `plant` outlives it.
  MissionExecutive(const MissionParams& params, MissionPlant& plant);

  /// Starts a run of `spec` (validated by the caller against the site).
  bool start(const MissionSpec& spec, const std::string& run_key, const MissionInputs& in,
             std::string* why);
  /// At once while driving or waiting; after the closure while sampling.
  bool pause(double now_s, std::string* why);
  bool resume(const MissionInputs& in, std::string* why);
  /// Ends the run: motors zero, chamber raised, every sample kept.
  void abort(const std::string& why, double now_s);
  /// The same for a fault the robot cannot go on from (the run ends failed).
  void fail(const std::string& why, double now_s);
  /// One tick (at MissionParams::tick_hz).
  void step(const MissionInputs& in);

  bool active() const { return run_ && !is_final(run_->state); }
  /// The current or last run (null before the first).
  const MissionRun* run() const { return run_ ? &*run_ : nullptr; }
  const MissionParams& params() const { return params_; }

 private:
  void enter(MissionState s, double now_s, std::string message, bool warning = false);
  void start_ring(const MissionInputs& in);
  void on_navigation_end(const MissionInputs& in);
  void on_closure_end(const ClosureOutcome& c, const MissionInputs& in);
  void attempt_failed(const std::string& fault, const MissionInputs& in);
  void next_ring(const MissionInputs& in);
  void continue_run(const MissionInputs& in);
  void go_home(const MissionInputs& in, const std::string& why);
  void finish(MissionState s, double now_s, std::string message);
  void stop_run(MissionState end, const std::string& why, double now_s);
  void set_visit(VisitStatus s, bool final, const std::string& message);
  bool low_battery(const MissionInputs& in) const;
  double timeout_of(MissionState s) const;

  MissionParams params_;
  MissionPlant& plant_;
  std::optional<MissionRun> run_;
  double state_since_s_ = 0.0;
  double attempt_since_s_ = 0.0;
  int failed_attempts_ = 0;  // of the current ring
  bool pause_after_closure_ = false;
  bool home_after_closure_ = false;
  bool waiting_on_return_ = false;  // kWaitingGnss stopped the way back, not a ring's leg
  MissionState paused_from_ = MissionState::kIdle;
  ClosureStart
      last_closure_;  // what the current ring's closure was asked with (a re-seat repeats it)
};

}  // namespace we::mission
