#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "robot/geometry/geodesy.hpp"
#include "robot/geometry/pose.hpp"
#include "robot/hal/battery.hpp"
#include "robot/kinematics/tracked_kinematics.hpp"
#include "robot/mission/mission.hpp"
#include "robot/site/site.hpp"

namespace we::runtime {

enum class RobotMode {
  kIdle,        ///< motors held at zero, waiting for a command
  kDemo,        ///< driving the site's scripted demo route
  kTeleop,      ///< following operator twists (dead-man timeout)
  kEStop,       ///< emergency stop latched: motors zero until released
  kSampling,    ///< standing still with the chamber down for a closure
  kNavigating,  ///< driving itself to a goal: plan, follow, and for a ring the TCP alignment
};
const char* to_string(RobotMode mode);

/// What the navigator is doing (navigation::NavStatus, as strings and numbers).
struct NavigationTelemetry {
  std::string phase = "idle";    ///< idle, planning, following, targeting, aligning
  std::string outcome = "none";  ///< of the last navigation: reached, blocked, no_path, ...
  std::string message;
  std::string ring;  ///< "" for a pose goal
  bool has_goal = false;
  geometry::Pose2 goal;  ///< the pose planned to (a ring's staging pose) [m, rad]
  double distance_left_m = 0.0;
  double eta_s = 0.0;
  double tracking_error_m = 0.0;
  double tcp_error_m = 0.0;      ///< estimated, during and after the alignment [m]
  double staging_time_s = -1.0;  ///< start to the staging pose [s]; -1 not yet
  double plan_ms = 0.0;
  double path_length_m = 0.0;  ///< of the last plan [m]
  int replans = 0;
  std::uint64_t path_seq = 0;      ///< GET /api/v1/robot/navigation/path has this path
  std::string targeting = "none";  ///< registered, centroid_fallback, taught_position
  int target_frames = 0;
  geometry::Vec2 target_odom = geometry::Vec2::Zero();  ///< the alignment's target, odom [m]
  double target_set_s = -1.0;                           ///< when it last moved [s]
  std::string controller = "idle";                      ///< the path follower's state
};

/// One ring of the mission under way.
struct MissionRingTelemetry {
  std::string ring;
  std::string status =
      "pending";  ///< pending, navigating, aligning, sampling, done, skipped, failed
  int attempts = 0;
  bool reached = false;
  bool sealed = false;
  bool reseated = false;  ///< quality control re-seated the chamber and sampled again
  std::string targeting = "none";
  double placement_error_m = -1.0;                             ///< estimated [m]; -1 none
  double staging_time_s = -1.0;                                ///< [s]; -1 never
  double co2_flux = std::numeric_limits<double>::quiet_NaN();  ///< best model [umol m-2 s-1]
  double ch4_flux = std::numeric_limits<double>::quiet_NaN();  ///< [nmol m-2 s-1]
  double n2o_flux = std::numeric_limits<double>::quiet_NaN();  ///< [nmol m-2 s-1]
  std::string fault;  ///< the last thing that went wrong at it
};

/// The mission executive (the current run, or the last one).
struct MissionTelemetry {
  std::string state = "idle";  ///< mission::to_string(MissionState)
  std::string run_key;
  std::string name;
  std::string message;
  int current = -1;  ///< index into rings while at one; -1 none
  std::vector<MissionRingTelemetry> rings;
  double elapsed_s = 0.0;
};

/// What storage reports to the loop (polled, never blocking for long).
struct SinkHealth {
  bool ok = true;                   ///< false while the database cannot be written
  std::string error;                ///< the reason while !ok
  std::size_t queued = 0;           ///< records waiting in memory for their commit
  std::uint64_t committed_seq = 0;  ///< every accepted record up to this number is on disk
  std::uint64_t dropped = 0;        ///< refused or lost records, all kinds
  double rows_per_s = 0.0;          ///< commit rate over about the last second
  double last_commit_ms = 0.0;      ///< the last commit's duration
  double max_commit_ms = 0.0;
  /// By kind, in the order of Record's alternatives (pose, event, visit, gas
  /// sample, flux, run, ring, site edit): refused by offer() (queue full,
  /// thinned, paused) ...
  std::array<std::uint64_t, 8> refused{};
  /// ... and accepted, then rejected by the database or given up.
  std::array<std::uint64_t, 8> failed{};
};

/// The newest analyzer record of the closure under way (the gas channel
/// of the WebSocket); `visit_key` is empty when no closure records.
struct LiveGas {
  std::string visit_key;
  std::string ring;
  std::string analyzer;
  std::uint64_t count = 0;  ///< records of the closure so far
  double t_s = 0.0;         ///< since the chamber touched down [s]
  double co2_ppm = std::numeric_limits<double>::quiet_NaN();
  double ch4_ppb = std::numeric_limits<double>::quiet_NaN();
  double n2o_ppb = std::numeric_limits<double>::quiet_NaN();
  double h2o_ppm = std::numeric_limits<double>::quiet_NaN();
};

struct Telemetry {
  std::uint64_t seq = 0;
  double sim_time_s = 0.0;  ///< loop clock [s] (real time on hardware)
  bool simulated = true;
  RobotMode mode = RobotMode::kIdle;
  geometry::Vec3 p_map_base = geometry::Vec3::Zero();  ///< [m]
  geometry::Rpy rpy_map_base;                          ///< [rad]
  geometry::Wgs84 wgs84;                               ///< base_link origin
  kinematics::Twist2 twist;                            ///< estimated body twist [m/s, rad/s]
  double left_rpm_cmd = 0.0;                           ///< motor set-points [r/min]
  double right_rpm_cmd = 0.0;
  double left_rpm = 0.0;  ///< measured motor speeds [r/min]
  double right_rpm = 0.0;
  hal::BatterySample battery;
  double odometry_distance_m = 0.0;   ///< distance driven per encoders [m]
  double position_sigma_m = 0.0;      ///< position UKF: horizontal 1 sigma [m]
  double yaw_sigma_rad = 0.0;         ///< position UKF: heading 1 sigma [rad]
  bool localization_gnss_ok = false;  ///< an RTK fix was fused within the timeout
  std::uint64_t demo_laps = 0;
  std::uint64_t loop_overruns = 0;
  std::uint64_t records_dropped = 0;  ///< storage queue overflow count
  SinkHealth storage;                 ///< the record sink's last report
  LiveGas gas;                        ///< the closure's newest record
  std::string lift_state = "none";    ///< lift::to_string of the lift controller
  double lift_mm = 0.0;               ///< carriage below the top switch [mm]
  std::string sampling;               ///< "" or "<ring>: <phase>"
  // Raw sensors, as decoded (the estimate above does not fuse them yet).
  int gnss_fix_type = -1;      ///< UBX fixType of the last NAV-PVT; -1 none yet
  int gnss_carr_soln = 0;      ///< 0 none, 1 RTK float, 2 RTK fixed
  geometry::Wgs84 gnss_wgs84;  ///< main antenna
  double gnss_h_acc_m = 0.0;
  double gnss_heading_deg = 0.0;  ///< moving-base heading, clockwise from north
  bool gnss_heading_valid = false;
  double imu_yaw_rate_rps = 0.0;
  double closure_elapsed_s = 0.0;
  // Ring perception: the last collar the target camera saw.
  std::string perception_detector;  ///< "classical", "onnx"; "" without perception
  bool perception_detected = false;
  std::string perception_ring;                              ///< nearest surveyed ring; "" none
  bool perception_registered = false;                       ///< else the centroid fallback
  geometry::Vec3 p_map_ring_seen = geometry::Vec3::Zero();  ///< [m]
  double perception_survey_offset_m = 0.0;  ///< horizontal, from the surveyed position [m]
  double perception_overlap = 0.0;
  double perception_time_ms = 0.0;
  double perception_age_s = -1.0;       ///< since the frame's capture [s]; -1 none yet
  std::uint64_t perception_frames = 0;  ///< frames looked at since the start
  NavigationTelemetry navigation;
  MissionTelemetry mission;
};

enum class EventLevel { kInfo, kWarning, kError };
const char* to_string(EventLevel level);

struct Event {
  double sim_time_s = 0.0;
  EventLevel level = EventLevel::kInfo;
  std::string kind;     ///< machine-readable, e.g. "estop", "mode"
  std::string message;  ///< for people
  /// Its number in the event log (the database's events.id, GET
  /// /api/v1/events?since=), given by the Outbox in emit order; 0 before.
  std::uint64_t seq = 0;
};

// Commands posted through RobotHandle; validated there, applied on the loop.
struct EStop {};
struct ReleaseEStop {};
struct SetDemo {
  bool enabled = true;
};
/// Operator twist; the robot stops when none arrives within teleop.timeout_s.
struct Teleop {
  kinematics::Twist2 twist;
};
/// Sample at the ring under the chamber (the nearest one within reach, or
/// the named one): lower, close for the closure time, compute and store the
/// fluxes, raise.
struct Sample {
  std::string ring;
};
/// Drive there on its own: to a ring's staging pose and then (unless
/// `align` is false) the chamber over the ring; or to a pose in map.
struct NavigateTo {
  std::string ring;                     ///< a ring of the site, or "" for `pose`
  std::optional<geometry::Pose2> pose;  ///< [m, rad] map
  bool align = true;
};
struct CancelNavigation {};
/// A run-time obstacle in the costmap (the obstacle layer): a disc in map.
struct AddObstacle {
  geometry::Vec2 p_map = geometry::Vec2::Zero();  ///< [m]
  double radius_m = 0.1;
};
struct ClearObstacles {};
/// Runs a mission (DESIGN.md section 6) on the robot's site.
struct StartMission {
  mission::MissionSpec spec;
  /// The run's key ("" : the robot makes one); a scheduler names its runs
  /// so that it can tell whether its request became a run.
  std::string run_key = {};
  std::int64_t schedule_id = 0;  ///< the stored schedule that started it; 0 none
};
struct PauseMission {};
struct ResumeMission {};
/// Ends the mission: motors zero, chamber raised, every sample kept.
struct AbortMission {
  std::string why = "aborted by the operator";
};
/// Teach mode: the ring under the chamber is where the estimate puts the
/// TCP now; refused unless RTK is fixed. A known name moves that ring.
struct TeachRing {
  std::string name;
  double collar_height_m = 0.05;   ///< rim above the ground [m]
  double inner_diameter_m = 0.20;  ///< [m]
};
/// An operator's edit of the robot's site map (the REST site routes): a ring
/// put (added, or moved and resized) or retired, or every no-go zone
/// replaced. Refused while a mission drives or the robot navigates (the map
/// under the path it follows would change); applied, it rebuilds the costmap
/// from the edited site and is stored (SiteEditRecord).
struct EditSite {
  static constexpr std::size_t kMaxZones = 256;
  static constexpr std::size_t kMaxZoneVertices = 4096;
  enum class Action { kPutRing, kRetireRing, kReplaceZones };
  Action action = Action::kPutRing;
  site::Ring ring;                    ///< kPutRing; kRetireRing reads only its name
  std::vector<site::NoGoZone> zones;  ///< kReplaceZones, vertices in `map` [m]
};
/// Applies `edit` to `site` (a ring put keeps what the twin emits under a
/// ring it moves). Returns why it cannot ("" when done): a ring to retire
/// that the site does not have. The caller validates the edited site.
std::string apply_site_edit(const EditSite& edit, site::Site& site);
/// An event from outside the loop (who did what, from the server's logins):
/// stored and broadcast like the robot's own, in order with them.
struct Note {
  EventLevel level = EventLevel::kInfo;
  std::string kind;  ///< e.g. "control", "auth"
  std::string message;
};
/// Lift maintenance by an operator, only while the robot stands idle with no
/// mission: re-home and lock, lower the chamber to the ground (as a closure
/// does; the tracks stay interlocked until it is back up), or raise it.
struct MoveLift {
  enum class Action { kHome, kLower, kRaise };
  Action action = Action::kHome;
};
const char* to_string(MoveLift::Action action);
using Command =
    std::variant<EStop, ReleaseEStop, SetDemo, Teleop, Sample, NavigateTo, CancelNavigation,
                 AddObstacle, ClearObstacles, StartMission, PauseMission, ResumeMission,
                 AbortMission, TeachRing, Note, MoveLift, EditSite>;

/// What RobotHandle::post() made of a command: refused there (with the
/// reason), or queued for the loop under `id`.
struct CommandResult {
  bool accepted = false;
  std::string message;
  std::uint64_t id = 0;  ///< 0 when refused before the loop saw it
};

/// What the loop made of a queued command: applied (its effect has begun),
/// or refused with the reason (the same text as the refusal's event).
struct CommandOutcome {
  std::uint64_t id = 0;
  bool accepted = true;
  std::string message;
  double sim_time_s = 0.0;  ///< the loop clock when applied [s]
};

// Records the loop hands to storage.
struct PoseRecord {
  double t_s = 0.0;                           ///< loop clock [s]
  double x = 0.0, y = 0.0, z = 0.0;           ///< p_map_base [m]
  double roll = 0.0, pitch = 0.0, yaw = 0.0;  ///< [rad]
  double vx = 0.0, wz = 0.0;                  ///< [m/s, rad/s]
  std::string source = "odometry";            ///< which estimate produced it
};
struct EventRecord {
  Event event;
};
/// A run: a mission's, or one Sample command's. Written when it starts,
/// when its state changes and when it ends.
struct RunRecord {
  std::string run_key;
  std::string site;
  std::string mission;  ///< the mission's name; "" for an inline mission or a Sample
  std::string status;   ///< runs.status: running, completed, aborted, failed
  std::string message;
  bool final = false;            ///< the run ended
  std::int64_t schedule_id = 0;  ///< runs.schedule_id; 0 none
};
/// A ring visit of a run; written as it goes (navigating, aligning,
/// sampling) and when it ends (done, skipped, failed). Fields left at their
/// "unknown" value do not overwrite what an earlier record stored.
struct VisitRecord {
  std::string run_key;
  std::string visit_key;
  std::string site;
  std::string ring;
  std::string status;         ///< ring_visits.status: navigating ... done, skipped, failed
  bool final = false;         ///< the visit ended
  double tcp_error_m = -1.0;  ///< estimated chamber-to-ring distance at touch-down [m]; < 0 unknown
  std::string message;
  int attempt = 0;                   ///< navigations to the ring so far; 0 unknown
  std::string targeting;             ///< registered, centroid_fallback, taught_position; "" unknown
  double staging_time_s = -1.0;      ///< start to the staging pose [s]; < 0 unknown
  std::optional<bool> sealed;        ///< the lift reported the chamber resting on the collar
  double chamber_area_m2 = 0.0;      ///< collar area the fluxes refer to [m2]
  double chamber_volume_m3 = 0.0;    ///< headspace + tubing + cell [m3]
  double chamber_pressure_pa = 0.0;  ///< used in the flux term [Pa]
  double chamber_temperature_k = 0.0;  ///< used in the flux term [K]
};
/// One analyzer record during a closure (concentrations in the analyzer's units).
struct GasSampleRecord {
  std::string visit_key;
  std::string analyzer;
  double t_s = 0.0;  ///< since the chamber touched down [s]
  double co2_ppm = std::numeric_limits<double>::quiet_NaN();
  double ch4_ppb = std::numeric_limits<double>::quiet_NaN();
  double n2o_ppb = std::numeric_limits<double>::quiet_NaN();
  double h2o_ppm = std::numeric_limits<double>::quiet_NaN();
  double cell_temperature_k = 0.0;
  double cell_pressure_pa = 0.0;
  int diag = 0;
};
/// One model's flux for one gas of a closure.
struct FluxRecord {
  std::string visit_key;
  std::string gas;    ///< co2, ch4, n2o
  std::string model;  ///< lm, hm
  double flux = 0.0;
  std::string units;
  double r2 = 0.0, rmse = 0.0, p_value = 0.0, mdf = 0.0, g_factor = 0.0, kappa_max = 0.0;
  int n = 0;
  bool best = false;
  std::string flags;
  double se = 0.0;              ///< standard error of the flux [flux units]
  double aicc = 0.0;            ///< corrected Akaike information criterion
  double window_start_s = 0.0;  ///< fitted window, since the chamber touched down [s]
  double window_end_s = 0.0;
};
/// A ring taught in the field: where it is and how well that was known.
struct RingRecord {
  std::string site;
  std::string name;
  double x_m = 0.0, y_m = 0.0;          ///< p_map [m]
  double lat_deg = 0.0, lon_deg = 0.0;  ///< WGS-84
  double collar_height_m = 0.05;
  double inner_diameter_m = 0.20;
  int carr_soln = 0;              ///< the fix it was taught on: 2 RTK fixed
  double position_sigma_m = 0.0;  ///< the estimate's horizontal 1 sigma then [m]
};
/// A site edit the loop applied (EditSite), for the store.
struct SiteEditRecord {
  std::string site;
  EditSite edit;
};
using Record = std::variant<PoseRecord, EventRecord, VisitRecord, GasSampleRecord, FluxRecord,
                            RunRecord, RingRecord, SiteEditRecord>;
static_assert(std::variant_size_v<Record> == std::tuple_size_v<decltype(SinkHealth::refused)>,
              "SinkHealth counts one entry per kind of Record");

/// Where the loop sends records. offer() must never block: it returns false
/// when the record had to be dropped (queue full).
class RecordSink {
 public:
  virtual ~RecordSink() = default;
  virtual bool offer(Record record) noexcept = 0;
  virtual SinkHealth health() const noexcept { return {}; }
  /// The number the next event is to be stored under (one past the
  /// largest stored), so that live events carry the log's own numbers.
  virtual std::uint64_t first_event_seq() const noexcept { return 1; }
};

}  // namespace we::runtime
