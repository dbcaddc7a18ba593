#pragma once

#include <string>
#include <vector>

#include "robot/gas/flux.hpp"
#include "robot/geometry/pose.hpp"
#include "robot/mission/ring_order.hpp"

namespace we::mission {

/// What a ring that cannot be sampled (not reached after its retries, or a
/// failed closure) does to the rest of the mission.
enum class RingFailurePolicy {
  kSkip,   ///< record it and go on with the next ring (the default: a bog is not a lab)
  kAbort,  ///< end the mission, chamber up
};
const char* to_string(RingFailurePolicy p);

/// A mission (DESIGN.md section 6): which rings, in which order, and how
/// each is sampled. Stored in `missions` or given inline.
struct MissionSpec {
  std::string name;                ///< the stored mission's name; "" for an inline one
  std::string site;                ///< the site it is for (the robot's site when "")
  std::vector<std::string> rings;  ///< in the order they are visited
  double closure_s = 300.0;        ///< chamber closed this long at each ring [s]
  double dead_band_s = 20.0;       ///< skipped at the start of each closure [s]
  int retries_per_ring = 1;        ///< attempts after the first (recovery, re-seat) [-]
  RingFailurePolicy on_ring_failure = RingFailurePolicy::kSkip;
  bool return_to_start = true;  ///< drive back to where the mission started
  /// Visit the rings in the order of least planned travel (Hybrid-A* costs
  /// between their staging poses, mission::best_ring_order) instead of as listed.
  bool optimise_order = false;

  /// Field errors ("closure_s: must be > 0 (got -1)"); rings are checked
  /// against the site by the robot.
  std::vector<std::string> validate() const;
};

/// The executive's limits (config `mission`): every state has a timeout.
struct MissionParams {
  /// Positioning waits for RTK fixed and a converged estimate; false where
  /// there is no sky (indoors the estimate is odometry from the start pose).
  bool require_rtk = true;
  double positioning_timeout_s = 120.0;  ///< RTK fixed and converged within this [s]
  double max_position_sigma_m = 0.05;    ///< converged: horizontal 1 sigma at most this [m]
  double navigation_timeout_s = 420.0;   ///< one attempt at a ring, alignment included [s]
  double sampling_margin_s = 300.0;      ///< lowering and raising: the closure time plus this [s]
  double gnss_wait_timeout_s = 600.0;    ///< waiting for RTK fixed again while navigating [s]
  double return_timeout_s = 600.0;       ///< driving back to the start [s]
  double low_battery_fraction = 0.20;    ///< state of charge below this: finish, raise, go home
  double max_pause_s = 3600.0;           ///< paused longer than this: the run is aborted [s]
  // The battery check before a start: what a mission will draw, from the
  // tour's length and the closures (the paper's robot: 35 Ah at about 27 V;
  // computers, analyzers and sensors about 185 W; driving about 0.15 Wh/m
  // more at 0.2 m/s).
  double battery_capacity_wh = 945.0;   ///< usable energy of a full battery [Wh]
  double idle_power_w = 185.0;          ///< drawn whatever the robot does [W]
  double drive_energy_wh_per_m = 0.15;  ///< driving's extra energy per metre [Wh/m]
  double tour_speed_mps = 0.2;          ///< average speed along the tour [m/s]
  double tour_path_factor = 1.5;        ///< planned path over straight-line distance [-]
  double ring_overhead_s = 60.0;  ///< per ring beyond the closure: staging, targeting, lift [s]
  // Automatic quality control of a closure (closure_quality_faults): a
  // leak or a bad fit re-seats the chamber and samples once more; both
  // closures are kept, the first one's row saying why.
  bool reseat_on_bad_closure = true;
  double qc_min_co2_r2 = 0.7;  ///< the CO2 linear fit's R2 at least this [-] ...
  /// ... judged (with the g-factor) only where CO2's flux is at least this
  /// many MDFs: a straight line in white noise has R2 = r^2 / (r^2 + 12)
  /// with r = flux / MDF, so a clean but short or weak closure (r = 4: R2
  /// 0.57) is no bad fit, while at r = 10 a clean one has R2 0.89 [-].
  double qc_fit_min_flux_over_mdf = 10.0;
  double qc_max_g_factor = 4.0;  ///< CO2's HM/LM flux ratio at most this [-]
  double qc_max_co2_drop_ppm =
      10.0;  ///< CO2 falling this much from one 10 s mean to the next: a leak [ppm]

  std::vector<std::string> validate() const;
};

/// What a mission is expected to draw from the battery [Wh]: the tour from
/// `start` through `rings` (map, in order) and back when the spec says so,
/// at idle power for the whole time plus driving's energy per metre. Each
/// leg is its planned path cost when `planned` has one (Hybrid-A* on the
/// costmap: planned[i][j] from i to j, 0 the start, k the k-th ring; it may
/// hold more rings than `rings`, whose prefix is priced), else its straight
/// line times tour_path_factor.
double estimate_energy_wh(const MissionSpec& spec, const std::vector<geometry::Vec2>& rings,
                          const geometry::Vec2& start, const MissionParams& params,
                          const TourCosts* planned = nullptr);

/// The chosen model's flux of one gas of a closure.
struct GasFlux {
  gas::Gas gas = gas::Gas::kCo2;
  std::string model;  ///< lm or hm
  double flux = 0.0;  ///< [umol m-2 s-1] for CO2, [nmol m-2 s-1] for CH4 and N2O
  double r2 = 0.0;    ///< of the linear model
  double mdf = 0.0;   ///< minimal detectable flux [flux units]
  double g_factor = 0.0;
  int n = 0;
  std::vector<std::string> flags;
};

/// A closure the executive asks for.
struct ClosureStart {
  std::string ring;
  std::string run_key;
  std::string visit_key;
  double closure_s = 0.0;     ///< 0: the robot's sampling.closure_s [s]
  double dead_band_s = -1.0;  ///< < 0: the robot's sampling.flux.dead_band_s [s]
  double tcp_error_m = 0.0;   ///< estimated chamber-to-ring distance at the start [m]
  int attempt = 1;            ///< navigations to this ring in its run so far
};

/// What became of one closure.
struct ClosureOutcome {
  std::string ring;
  std::string visit_key;
  int attempt = 1;
  bool completed = false;  ///< the closure ran its time and its fluxes were computed
  bool sealed = false;     ///< the lift reported the chamber resting on the collar
  /// False when the chamber may not be up and locked (a lift fault, a raise
  /// that failed): nothing may drive, so no mission can go on.
  bool recoverable = true;
  std::string message;  ///< why it did not complete
  std::vector<GasFlux> fluxes;
  /// The largest fall of CO2 from one 10 s mean of the closure to the next
  /// (outside air rushing in when the seal breaks) [ppm].
  double co2_max_drop_ppm = 0.0;
};

/// What is wrong with a completed closure, one text per fault, empty when
/// nothing: CO2 not rising (its flux at or below the MDF: a sealed chamber
/// over a wetland soil always gains CO2 in the dark), the CO2 fit's R2
/// below qc_min_co2_r2 or a g-factor above qc_max_g_factor (both where the
/// flux is at least qc_fit_min_flux_over_mdf MDFs), a sudden drop.
std::vector<std::string> closure_quality_faults(const ClosureOutcome& c, const MissionParams& p);

enum class VisitStatus { kPending, kNavigating, kTargeting, kSampling, kDone, kSkipped, kFailed };
/// ring_visits.status (pending is never stored).
const char* to_string(VisitStatus s);

/// One ring of a run.
struct RingVisit {
  std::string ring;
  std::string visit_key;  ///< "" until the first attempt
  VisitStatus status = VisitStatus::kPending;
  bool reached = false;             ///< the navigator put the TCP over it
  double staging_time_s = -1.0;     ///< the last attempt's start to its staging pose [s]; -1 never
  std::string targeting = "none";   ///< registered, centroid_fallback, taught_position
  double placement_error_m = -1.0;  ///< estimated TCP to the target at touch-down [m]; -1 none
  bool sealed = false;
  int attempts = 0;       ///< navigations started (recoveries included)
  bool reseated = false;  ///< the first closure failed quality control and was sampled again
  std::vector<GasFlux> fluxes;
  std::vector<std::string> faults;  ///< what went wrong, in order
};

enum class MissionState {
  kIdle,         ///< no mission
  kPositioning,  ///< waiting for RTK fixed and a converged estimate
  kNavigating,   ///< to the current ring's staging pose
  kTargeting,    ///< perception and the TCP alignment over the ring
  kSampling,     ///< the lift and closure cycle
  kWaitingGnss,  ///< stopped: RTK lost while navigating
  kPaused,       ///< stopped by the operator; resume goes on with the current ring
  kReturning,    ///< to the start pose
  kCompleted,
  kAborted,  ///< by the operator, the e-stop or a storage fault
  kFailed,   ///< a fault the mission could not go on from
};
const char* to_string(MissionState s);
bool is_final(MissionState s);

/// A mission's run: its status and one visit per ring.
struct MissionRun {
  std::string run_key;
  MissionSpec spec;
  MissionState state = MissionState::kIdle;
  std::string message;  ///< the last state change's reason
  std::vector<RingVisit> visits;
  std::size_t current = 0;  ///< index into visits while at a ring
  geometry::Pose2 start_pose;
  double started_s = 0.0;
  double ended_s = -1.0;
  bool low_battery = false;  ///< went home early

  /// runs.status: running, completed, aborted, failed.
  const char* run_status() const;
};

}  // namespace we::mission
