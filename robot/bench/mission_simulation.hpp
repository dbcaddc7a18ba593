#pragma once

#include <functional>
#include <string>
#include <vector>

#include "robot/bench/fault_injection.hpp"
#include "robot/mission/mission.hpp"
#include "robot/runtime/robot.hpp"
#include "robot/sim/twin.hpp"

namespace we::bench {

/// One mission run headless in lockstep on the twin (DESIGN.md section 6
/// end to end), graded against the twin's truth.
struct MissionSimulationOptions {
  runtime::RobotParams robot;  ///< as the configuration builds it (lockstep is forced)
  sim::TwinParams twin;
  site::Site site;
  mission::MissionSpec spec;
  /// Simulated seconds before the run counts as timed out; 0: from the spec
  /// (each ring's closure plus 10 minutes, plus 10 minutes) [s].
  double timeout_s = 0.0;
  runtime::RecordSink* sink = nullptr;  ///< where the robot's records go (may be null)
  /// Faults injected into the twin on their triggers and graded in the result.
  std::vector<sim::FaultSpec> faults;
  /// Switches the faults the twin does not own (disk_full: whoever owns the
  /// database); without it such a fault is reported not injected.
  ExternalFault external_fault;
  /// After the run: "" when every record the sink acknowledged is in the
  /// database, else what is missing (null: not checked).
  std::function<std::string()> audit_records;
};

/// A flux the robot measured next to the twin's truth.
struct FluxVsTruth {
  double measured = 0.0;  ///< the best model's [umol or nmol m-2 s-1]; NaN none
  double truth = 0.0;     ///< the twin's undisturbed flux
};

struct MissionSimulationRing {
  std::string ring;
  std::string status;     ///< the visit's: done, skipped, failed, ...
  std::string targeting;  ///< registered, centroid_fallback, taught_position, none
  std::string fault;      ///< the last thing that went wrong
  bool reached = false;
  bool reseated = false;  ///< quality control sampled it a second time
  double staging_time_s = -1.0;
  double placement_error_mm = -1.0;            ///< true: chamber rim centre to the true ring
  double estimated_placement_error_mm = -1.0;  ///< the robot's own estimate
  bool sealed = false;                         ///< true: the twin's chamber was gas-tight
  int attempts = 0;
  FluxVsTruth co2, ch4, n2o;
};

struct MissionSimulationResult {
  std::string status;  ///< the run's: completed, aborted, failed, timeout
  std::string message;
  std::vector<MissionSimulationRing> rings;
  int sealed = 0;  ///< rings whose chamber was truly sealed
  int collisions = 0;
  int no_go_entries = 0;
  double sim_seconds = 0.0;
  double wall_seconds = 0.0;
  double realtime_factor = 0.0;  ///< simulated over wall seconds
  double battery_used_wh = 0.0;  ///< the twin's battery model
  double distance_m = 0.0;       ///< driven, by the twin's truth [m]
  /// The map estimate against the truth, in the plane, sampled every 0.1 s:
  /// the worst over the run and at its end [m].
  double max_map_error_m = 0.0;
  double max_map_error_t_s = 0.0;  ///< when it was largest (sim time) [s]
  double final_map_error_m = 0.0;
  /// Every contact and no-go entry: when, what, and the mission's state then.
  struct Contact {
    double t_s = 0.0;
    std::string kind;  ///< collision, no_go_entry
    std::string what;
    std::string mission_state;
  };
  std::vector<Contact> contacts;
  /// Driven (truth) while the chamber was not up and locked: the interlock
  /// says never [m].
  double driven_chamber_down_m = 0.0;
  std::vector<FaultOutcome> faults;  ///< one per injected fault, in the options' order
};

/// The truth is read here and only here; the robot sees the twin's sensors.
MissionSimulationResult run_mission_simulation(const MissionSimulationOptions& opt);

}  // namespace we::bench
