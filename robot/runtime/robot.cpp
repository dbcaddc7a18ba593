#include "robot/runtime/robot.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "robot/common/checks.hpp"
#include "robot/mission/ring_order.hpp"
#include "robot/runtime/robot_shared.hpp"
#include "robot/runtime/telemetry_builder.hpp"
#include "robot/site/collar_model.hpp"

namespace we::runtime {

const char* to_string(RobotMode mode) {
  switch (mode) {
    case RobotMode::kIdle:
      return "idle";
    case RobotMode::kDemo:
      return "demo";
    case RobotMode::kTeleop:
      return "teleop";
    case RobotMode::kEStop:
      return "estop";
    case RobotMode::kSampling:
      return "sampling";
    case RobotMode::kNavigating:
      return "navigating";
  }
  return "unknown";
}

const char* to_string(EventLevel level) {
  switch (level) {
    case EventLevel::kInfo:
      return "info";
    case EventLevel::kWarning:
      return "warning";
    case EventLevel::kError:
      return "error";
  }
  return "unknown";
}

std::string apply_site_edit(const EditSite& edit, site::Site& site) {
  switch (edit.action) {
    case EditSite::Action::kPutRing:
      if (site::Ring* ring = site.find_ring(edit.ring.name)) {
        // What the twin emits under a collar is not the operator's to edit.
        site::Ring moved = edit.ring;
        moved.sim_flux_co2 = ring->sim_flux_co2;
        moved.sim_flux_ch4 = ring->sim_flux_ch4;
        moved.sim_flux_n2o = ring->sim_flux_n2o;
        *ring = moved;
      } else {
        site.rings.push_back(edit.ring);
      }
      return "";
    case EditSite::Action::kRetireRing:
      if (std::erase_if(site.rings,
                        [&](const site::Ring& r) { return r.name == edit.ring.name; }) == 0)
        return "no ring named '" + edit.ring.name + "'";
      return "";
    case EditSite::Action::kReplaceZones:
      site.no_go_zones = edit.zones;
      return "";
  }
  return "";
}

const char* to_string(MoveLift::Action action) {
  switch (action) {
    case MoveLift::Action::kHome:
      return "home";
    case MoveLift::Action::kLower:
      return "lower";
    case MoveLift::Action::kRaise:
      return "raise";
  }
  return "home";
}

const char* to_string(StorageFaultPolicy policy) {
  switch (policy) {
    case StorageFaultPolicy::kContinue:
      return "continue";
    case StorageFaultPolicy::kAbort:
      return "abort";
  }
  return "unknown";
}

namespace {
constexpr auto prefixed = common::add_prefixed;
using common::join_errors;
}  // namespace

std::vector<std::string> RobotParams::validate() const {
  std::vector<std::string> errors;
  prefixed(errors, "kinematics.", kinematics.validate());
  prefixed(errors, "executor.", executor.validate());
  prefixed(errors, "demo.", demo.validate());
  prefixed(errors, "costmap.", costmap.validate(footprint));
  prefixed(errors, "lift.", lift.validate());
  prefixed(errors, "sampling.", sampling.validate());
  prefixed(errors, "localization.", localization.validate());
  if (perception.enabled) prefixed(errors, "perception.", perception.validate());
  prefixed(errors, "planning.", planning.validate());
  prefixed(errors, "navigation.", navigation.validate());
  prefixed(errors, "velocity_loop.", velocity_loop.validate());
  prefixed(errors, "mission.", mission.validate());
  prefixed(errors, "rates.", rates.validate());
  prefixed(errors, "teleop.", teleop.validate());
  prefixed(errors, "watchdog.", watchdog.validate());
  return errors;
}

std::vector<std::string> LoopRates::validate() const {
  std::vector<std::string> errors;
  auto rate = [&](const char* name, double hz) {
    if (!(hz > 0.0 && hz <= 1000.0)) common::fail(errors, name, "must be within (0, 1000] Hz", hz);
  };
  rate("encoders", encoders_hz);
  rate("control", control_hz);
  rate("telemetry", telemetry_hz);
  rate("battery", battery_hz);
  rate("pose_log", pose_log_hz);
  rate("imu", imu_hz);
  rate("gnss", gnss_hz);
  return errors;
}

std::vector<std::string> WatchdogParams::validate() const {
  std::vector<std::string> errors;
  if (!(imu_timeout_s > 0.0 && imu_timeout_s <= 10.0))
    common::fail(errors, "imu_timeout_s", "must be within (0, 10] s", imu_timeout_s);
  return errors;
}

std::vector<std::string> TeleopParams::validate() const {
  std::vector<std::string> errors;
  common::require_positive(errors, "timeout_s", timeout_s);
  common::require_positive(errors, "max_speed_mps", max_speed_mps);
  common::require_positive(errors, "max_yaw_rate_rps", max_yaw_rate_rps);
  return errors;
}

// The mission executive's hands: each call acts on the loop at once.
class Robot::Plant final : public mission::MissionPlant {
 public:
  explicit Plant(Robot& robot) : r_(robot) {}

  bool navigate_to_ring(const std::string& ring, std::string* why) override {
    return r_.begin_navigation(NavigateTo{ring, std::nullopt, true}, r_.clock_.now(), why);
  }
  bool navigate_to_pose(const geometry::Pose2& T_map_goal, std::string* why) override {
    return r_.begin_navigation(NavigateTo{"", T_map_goal, false}, r_.clock_.now(), why);
  }
  void stop_navigation(const std::string& why) override {
    r_.stop_navigation(why, r_.clock_.now());
  }
  bool start_closure(const ClosureStart& closure, std::string* why) override {
    return r_.begin_closure(closure, r_.clock_.now(), why);
  }
  void abort_closure(const std::string& why) override { r_.abort_sampling(why, r_.clock_.now()); }
  void run_changed(const mission::MissionRun& run, bool warning) override {
    const bool final = mission::is_final(run.state);
    r_.emit(warning ? EventLevel::kWarning : EventLevel::kInfo, "mission",
            std::string("mission ") + mission::to_string(run.state) + ": " + run.message,
            r_.clock_.now());
    r_.offer(RunRecord{run.run_key, r_.site_.name, run.spec.name, run.run_status(), run.message,
                       final, r_.mission_schedule_id_});
  }
  void visit_changed(const mission::MissionRun& run, const mission::RingVisit& v, bool final,
                     const std::string& message) override {
    VisitRecord rec;
    rec.run_key = run.run_key;
    rec.visit_key = v.visit_key;
    rec.site = r_.site_.name;
    rec.ring = v.ring;
    rec.status = mission::to_string(v.status);
    rec.final = final;
    rec.message = message;
    rec.attempt = v.attempts;
    if (v.reached) {
      rec.targeting = v.targeting;
      rec.tcp_error_m = v.placement_error_m;
    }
    rec.staging_time_s = v.staging_time_s;
    r_.offer(std::move(rec));
  }

 private:
  Robot& r_;
};

Robot::Robot(const RobotParams& params, const site::Site& site,
             std::unique_ptr<hal::DeviceSet> devices, time::Clock& clock, RecordSink* sink)
    : params_(params),
      site_(site),
      devices_(std::move(devices)),
      clock_(clock),
      sink_(sink),
      kinematics_(params.kinematics),
      ltp_(site.datum),
      localization_(params.localization, kinematics_, site.datum,
                    geometry::to_isometry(site.start_pose)),
      intake_(*devices_, localization_),
      executor_(clock, params.executor),
      shared_(std::make_shared<RobotShared>()),
      motion_(params.velocity_loop, kinematics_, devices_->drive()),
      outbox_(*shared_, sink) {
  if (auto errors = params.validate(); !errors.empty())
    throw std::invalid_argument(join_errors("robot", errors));
  if (auto errors = site.validate(); !errors.empty())
    throw std::invalid_argument(join_errors("site", errors));
  if (!devices_) throw std::invalid_argument("robot: no devices");

  for (const auto& f : params.frames) frames_.set_static(f.parent, f.child, f.T_parent_child);
  // REP-105: odom -> base_link is the 3D odometry (continuous, drifts);
  // map -> odom is what the position UKF says on top of it (it jumps).
  frames_.set_dynamic("map", "odom", geometry::Isometry3::Identity());
  frames_.set_dynamic("odom", "base_link", geometry::to_isometry(site.start_pose));

  if (site.demo_route.size() >= 2) demo_.emplace(params.demo, site.demo_route);
  costmap_ = std::make_shared<const mapping::Costmap>(
      mapping::Costmap::from_site(site, params.costmap, params.footprint));
  planning_ = std::make_unique<navigation::PlanningService>(params.planning);
  navigator_ = std::make_unique<navigation::Navigator>(
      params.navigation, *planning_, [this](bool warning, const std::string& message) {
        emit(warning ? EventLevel::kWarning : EventLevel::kInfo, "navigation", message,
             clock_.now());
      });

  {
    std::lock_guard lock(shared_->mutex);
    shared_->executor = &executor_;
    shared_->max_teleop_speed_mps = params.teleop.max_speed_mps;
    shared_->max_teleop_yaw_rate_rps = params.teleop.max_yaw_rate_rps;
    shared_->post_to_loop = [this](std::uint64_t id, const Command& c) {
      executor_.post([this, id, c] { apply(id, c, clock_.now()); });
    };
    shared_->latest.simulated = devices_->simulated();
    shared_->costmap = costmap_;
    shared_->planning = planning_.get();
    for (const auto& r : site.rings) shared_->rings[r.name] = r.p_map;
    shared_->site = std::make_shared<const site::Site>(site_);
  }
  if (devices_->lift() != nullptr) {
    lift_.emplace(params.lift, *devices_->lift());
    sampling_.emplace(params.sampling, site.name, *lift_, outbox_);
  }
  plant_ = std::make_unique<Plant>(*this);
  mission_ = std::make_unique<mission::MissionExecutive>(params.mission, *plant_);
  std::string perception_note;
  if (params.perception.enabled) {
    for (auto* c : devices_->cameras())
      if (c->name() == params.perception.camera) perception_camera_ = c;
    for (const auto& c : params.cameras) {
      if (c.name != params.perception.camera) continue;
      perception_frame_ = c.frame_id;
      perception_intrinsics_ = c.intrinsics;
    }
    if (perception_camera_ == nullptr || !frames_.has_frame(perception_frame_)) {
      perception_camera_ = nullptr;
      perception_note = "ring perception off: no camera '" + params.perception.camera +
                        "' with a frame in robot.frames";
    } else {
      auto pp = params.perception;
      if (!site.rings.empty()) pp.pose.collar = site::collar_geometry(site.rings.front());
      perception_ = std::make_unique<RingPerception>(pp, site);
      perception_note =
          "ring perception on camera '" + pp.camera + "': " + perception_->detector_message();
    }
  }
  add_tasks();
  const auto now = clock_.now();
  if (!perception_note.empty())
    emit(perception_ ? EventLevel::kInfo : EventLevel::kWarning, "perception", perception_note,
         now);
  if (lift_) lift_->home(now);  // the robot may not drive until the lift is home and locked
  if (params.demo_on_start && demo_) {
    set_mode(RobotMode::kDemo, now, "demo route on start");
  } else {
    emit(EventLevel::kInfo, "mode", "robot idle", now);
  }
  // The first snapshot already carries the battery: a status request may
  // come before the loop's first battery tick.
  on_battery(now);
  on_telemetry(now);
}

Robot::~Robot() {
  stop();
  std::lock_guard lock(shared_->mutex);
  shared_->post_to_loop = nullptr;
  shared_->pending_outcomes.clear();
  shared_->executor = nullptr;
}

RobotHandle Robot::handle() const { return RobotHandle(shared_); }

void Robot::add_tasks() {
  // Order matters for ticks due at the same instant: world first, then
  // sensors, then control, then outputs.
  if (devices_->step_rate_hz() > 0.0) {
    executor_.add_task("sim.step", devices_->step_rate_hz(),
                       [this](time::Time now) { devices_->step(now); });
  }
  executor_.add_task("drive.encoders", params_.rates.encoders_hz,
                     [this](time::Time now) { on_encoders(now); });
  executor_.add_task("localization", params_.localization.output_rate_hz,
                     [this](time::Time now) { on_localization(now); });
  executor_.add_task("control", params_.rates.control_hz,
                     [this](time::Time now) { on_control(now); });
  executor_.add_task("battery", params_.rates.battery_hz,
                     [this](time::Time now) { on_battery(now); });
  if (devices_->imu() != nullptr) {
    executor_.add_task("imu", params_.rates.imu_hz, [this](time::Time now) { on_imu(now); });
  }
  if (devices_->gnss() != nullptr) {
    executor_.add_task("gnss", params_.rates.gnss_hz, [this](time::Time now) { on_gnss(now); });
  }
  if (!devices_->analyzers().empty()) {
    executor_.add_task("gas", params_.sampling.gas_poll_hz,
                       [this](time::Time now) { on_gas(now); });
  }
  if (perception_) {
    executor_.add_task("perception", params_.perception.rate_hz,
                       [this](time::Time now) { on_perception(now); });
  }
  executor_.add_task("telemetry", params_.rates.telemetry_hz,
                     [this](time::Time now) { on_telemetry(now); });
  executor_.add_task("log.poses", params_.rates.pose_log_hz,
                     [this](time::Time now) { on_pose_log(now); });
}

void Robot::start() {
  if (thread_.joinable()) throw std::logic_error("robot: already started");
  if (perception_) perception_->start_worker();
  planning_->start_worker();
  if (executor_.params().realtime_priority > 0) {
    // Said once the loop runs (run() sets the priority on its own thread).
    executor_.post([this] {
      const std::string why = executor_.realtime_error();
      emit(why.empty() ? EventLevel::kInfo : EventLevel::kWarning, "loop",
           why.empty() ? "robot loop at real-time priority " +
                             std::to_string(executor_.params().realtime_priority)
                       : "robot loop stays at the normal priority: " + why,
           executor_.clock().now());
    });
  }
  thread_ = std::thread([this] { executor_.run(); });
}

void Robot::stop() {
  {
    // No more previews: without its worker the service would plan in the caller.
    std::lock_guard lock(shared_->mutex);
    shared_->planning = nullptr;
  }
  executor_.stop();
  if (thread_.joinable()) thread_.join();
  if (perception_) perception_->stop_worker();
  planning_->stop_worker();
  devices_->drive().stop();
}

void Robot::run_for(time::Time duration) {
  if (thread_.joinable()) throw std::logic_error("robot: run_for while the loop thread runs");
  executor_.run_for(duration);
}

geometry::Isometry3 Robot::T_map_base() const { return *frames_.lookup("map", "base_link"); }

bool Robot::rtk_fixed() const {
  return estimate_ && estimate_->gnss_ok && intake_.last_pvt() &&
         intake_.last_pvt()->carr_soln == 2;
}

void Robot::on_encoders(time::Time /*now*/) { intake_.poll_encoders(); }

// The position UKF's output at its rate: the frames tree, then control and
// telemetry read it from there.
void Robot::on_localization(time::Time now) {
  estimate_ = localization_.estimate(now);
  const geometry::Isometry3 T_odom_base = localization_.T_odom_base();
  frames_.set_dynamic("odom", "base_link", T_odom_base);
  frames_.set_dynamic("map", "odom", estimate_->T_map_base * T_odom_base.inverse());
}

void Robot::on_control(time::Time now) {
  if (lift_) lift_->tick(now);
  const double dt = time::to_seconds(now - last_control_);
  last_control_ = now;
  kinematics::Twist2 cmd;
  switch (mode_) {
    case RobotMode::kEStop:
      motion_.stop();
      return;
    case RobotMode::kNavigating: {
      cmd = navigator_->update(navigation_inputs(now));
      sightings_.clear();
      if (!navigator_->active()) {
        cmd = {};
        const auto& st = navigator_->status();
        set_mode(RobotMode::kIdle, now,
                 std::string("navigation ") + navigation::to_string(st.outcome));
      }
      break;
    }
    case RobotMode::kSampling:
      if (sampling_) sampling_->step(now);
      if (!sampling_ || !sampling_->active()) set_mode(RobotMode::kIdle, now, "sampling ended");
      break;
    case RobotMode::kTeleop:
      if (time::to_seconds(now - teleop_stamp_) > params_.teleop.timeout_s) {
        set_mode(RobotMode::kIdle, now, "teleop timed out (dead-man)");
      } else {
        cmd = teleop_twist_;
      }
      break;
    case RobotMode::kDemo:
      cmd = demo_->update(geometry::to_pose2(T_map_base()));
      break;
    case RobotMode::kIdle:
      break;
  }
  // A closure that ended goes to whoever started it; then the mission
  // takes its step (it may start the next navigation or closure).
  std::optional<ClosureOutcome> closure = sampling_ ? sampling_->take_outcome() : std::nullopt;
  if (closure) closure_ended_odom_ = localization_.T_odom_base().translation().head<2>();
  if (closure && !standalone_run_.empty()) {
    end_standalone_run(*closure, now);
    closure.reset();
  }
  if (mission_->active()) mission_->step(mission_inputs(now, std::move(closure)));
  if (mode_ != RobotMode::kNavigating && mode_ != RobotMode::kTeleop && mode_ != RobotMode::kDemo)
    cmd = {};
  // Interlock: no driving unless the chamber is up and locked.
  const bool motion_allowed = !lift_ || lift_->home_locked();
  if (motion_.drive(cmd, motion_allowed, intake_.last_encoders(), now, dt))
    emit(EventLevel::kInfo, "lift",
         std::string("waiting for the lift (") + lift::to_string(lift_->state()) +
             ") to be home and locked before driving",
         now);
}

void Robot::on_battery(time::Time /*now*/) { intake_.poll_battery(); }

void Robot::on_perception(time::Time now) {
  if (auto o = perception_->take()) publish(*o, now);
  if (perception_->busy()) return;
  // Standing for a closure, with the chamber between the camera and the
  // collar, a frame tells nothing new for the cost of a render (the twin's
  // costliest sensor) or of the worker (a real camera).
  if (mode_ == RobotMode::kSampling) return;
  // Navigating: the frames of targeting and aligning place the TCP; backing
  // out of a ring just sampled, the collar sweeps across the image as the
  // robot leaves, the sightings that fix the map heading for the next leg.
  // Following a path, a frame adds little more (RingPerceptionParams).
  if (mode_ == RobotMode::kNavigating && !params_.perception.while_following && navigator_) {
    const auto phase = navigator_->status().phase;
    if (phase == navigation::NavPhase::kPlanning || phase == navigation::NavPhase::kFollowing)
      return;
  }
  // Look only while a surveyed ring is within range and in view of the
  // camera (rendering a frame is the twin's costliest sensor, and a real
  // camera's frames cost the worker): the frames tree gives the camera in map
  // (map -> odom -> base_link -> mount); the ring is taken on the ground at
  // base_link's height.
  const auto T_map_camera = frames_.lookup("map", perception_frame_);
  if (!T_map_camera) return;
  const geometry::Isometry3 T_camera_map = T_map_camera->inverse();
  const double ground_z = T_map_base().translation().z();
  const auto& K = perception_intrinsics_;
  bool in_view = false;
  for (const auto& ring : site_.rings) {
    const geometry::Vec3 p_map(ring.p_map.x(), ring.p_map.y(), ground_z);
    if ((p_map - T_map_camera->translation()).head<2>().norm() > params_.perception.max_range_m)
      continue;
    const geometry::Vec3 p = T_camera_map * p_map;
    if (!(p.z() > 0.05)) continue;
    const double margin = K.fx * 0.5 * ring.inner_diameter_m / p.z();
    const double u = K.fx * p.x() / p.z() + K.cx, v = K.fy * p.y() / p.z() + K.cy;
    in_view =
        in_view || (u > -margin && u < K.width + margin && v > -margin && v < K.height + margin);
  }
  if (!in_view) return;
  const auto T_odom_camera = frames_.lookup("odom", perception_frame_);
  if (!T_odom_camera) return;
  auto frame = perception_camera_->capture();
  if (!frame) return;
  ++perception_frames_;
  perception_->submit({std::move(*frame), *T_map_camera, *T_odom_camera, now});
  // Without a worker (lockstep) the result is ready at once.
  if (auto o = perception_->take()) publish(*o, now);
}

void Robot::publish(const RingObservation& o, time::Time now) {
  // The frame keeps the last collar seen; a frame without one moves nothing.
  if (o.detected) frames_.set_dynamic("map", "ring_seen", o.T_map_ring);
  if (o.detected && !o.ring.empty() && mode_ == RobotMode::kNavigating) {
    sightings_.push_back({o.ring, o.T_odom_ring.translation().head<2>(), o.stamp_s, o.registered});
  }
  if (o.registered && !o.ring.empty()) correct_from_ring(o);
  // One event when what is seen changes (another ring, or registration won
  // or lost), not one per frame.
  const bool changed = !last_observation_ || last_observation_->ring != o.ring ||
                       last_observation_->registered != o.registered ||
                       last_observation_->detected != o.detected;
  last_observation_ = o;
  if (!changed || !o.detected) return;
  char text[200];
  if (o.ring.empty()) {
    std::snprintf(text, sizeof text, "a collar %.2f m from every surveyed ring (%s)",
                  o.survey_offset_m, o.message.c_str());
    emit(EventLevel::kWarning, "perception", text, now);
  } else if (o.registered) {
    std::snprintf(text, sizeof text, "ring %s registered %.1f cm from its survey (overlap %.2f)",
                  o.ring.c_str(), 100.0 * o.survey_offset_m, o.overlap);
    emit(EventLevel::kInfo, "perception", text, now);
  } else {
    std::snprintf(text, sizeof text, "ring %s seen, centroid fallback %.1f cm from its survey: %s",
                  o.ring.c_str(), 100.0 * o.survey_offset_m, o.message.c_str());
    emit(EventLevel::kWarning, "perception", text, now);
  }
}

// A registered ring is a surveyed landmark: where the robot sees it against
// where the site says it is corrects the map pose. Only registrations (a
// centroid guess is off by centimetres), and only rings of the site.
void Robot::correct_from_ring(const RingObservation& o) {
  const auto ring = std::find_if(site_.rings.begin(), site_.rings.end(),
                                 [&o](const site::Ring& r) { return r.name == o.ring; });
  const auto T_base_camera = frames_.lookup("base_link", perception_frame_);
  if (ring == site_.rings.end() || !T_base_camera) return;
  // base_link at the capture, from the sighting itself: odom -> camera -> base.
  const geometry::Isometry3 T_odom_base_capture =
      o.T_odom_ring * o.T_camera_ring.inverse() * T_base_camera->inverse();
  localization_.on_ring_landmark(o.T_odom_ring.translation(), T_odom_base_capture, ring->p_map);
}

void Robot::on_telemetry(time::Time now) {
  Telemetry t;
  t.seq = ++telemetry_seq_;
  t.sim_time_s = time::to_seconds(now);
  t.simulated = devices_->simulated();
  t.mode = mode_;
  const auto T = T_map_base();
  t.p_map_base = T.translation();
  t.rpy_map_base = geometry::rpy_from_rotation(T.linear());
  t.wgs84 = ltp_.to_wgs84(t.p_map_base);
  t.twist = intake_.encoder_twist();
  t.left_rpm_cmd = motion_.rpm_cmd().left;
  t.right_rpm_cmd = motion_.rpm_cmd().right;
  if (intake_.last_encoders()) {
    t.left_rpm = intake_.last_encoders()->left_motor_rpm;
    t.right_rpm = intake_.last_encoders()->right_motor_rpm;
  }
  t.battery = intake_.battery();
  t.odometry_distance_m = localization_.odometry_distance_m();
  if (estimate_) {
    t.position_sigma_m = estimate_->position_sigma_m;
    t.yaw_sigma_rad = estimate_->yaw_sigma_rad;
    t.localization_gnss_ok = estimate_->gnss_ok;
  }
  t.demo_laps = demo_ ? demo_->laps() : 0;
  t.loop_overruns = executor_.total_overruns();
  t.records_dropped = outbox_.dropped();
  if (sink_ != nullptr) t.storage = sink_->health();
  if (lift_) {
    t.lift_state = lift::to_string(lift_->state());
    t.lift_mm = lift_->position_mm();
  }
  add_gnss(intake_.last_pvt(), intake_.last_relpos(), t);
  if (intake_.last_imu()) t.imu_yaw_rate_rps = intake_.last_imu()->angular_velocity.z();
  if (perception_) t.perception_detector = std::string(perception_->detector_name());
  t.perception_frames = perception_frames_;
  if (last_observation_) add_perception(*last_observation_, now, t);
  t.navigation = navigation_telemetry(navigator_->status());
  if (navigator_->status().path_seq != published_path_seq_) publish_navigation_path();
  if (sampling_) {
    t.sampling = sampling_->phase_text();
    t.closure_elapsed_s = sampling_->closure_elapsed_s(now);
    t.gas = sampling_->live_gas();
  }
  t.mission = mission_telemetry(now);

  std::vector<RobotHandle::TelemetryFn> subs;
  {
    std::lock_guard lock(shared_->mutex);
    shared_->latest = t;
    for (const auto& [id, fn] : shared_->telemetry_subs) subs.push_back(fn);
  }
  for (const auto& fn : subs) fn(t);
  on_storage_health(t.storage, now);
  if (const auto drops = outbox_.take_new_drops(); drops > 0) {
    std::ostringstream m;
    m << "storage queue full: " << drops << " records dropped";
    emit(EventLevel::kWarning, "storage", m.str(), now);
  }
}

void Robot::on_storage_health(const SinkHealth& health, time::Time now) {
  // One event when storage fails and one when it is back, not one per record.
  if (health.ok == storage_ok_) return;
  storage_ok_ = health.ok;
  if (health.ok) {
    emit(EventLevel::kInfo, "storage", "the database is writable again; held records written", now);
    return;
  }
  emit(EventLevel::kError, "storage",
       "the database cannot be written (" + health.error +
           "): science records are held in memory, the pose log is paused; policy: " +
           to_string(params_.on_storage_fault),
       now);
  if (params_.on_storage_fault != StorageFaultPolicy::kAbort) return;
  mission_->abort("storage fault: " + health.error, time::to_seconds(now));
  abort_sampling("storage fault: " + health.error, now);
  if (navigator_->active())
    navigator_->cancel(navigation::NavOutcome::kCancelled, time::to_seconds(now), "storage fault");
  if (mode_ == RobotMode::kDemo || mode_ == RobotMode::kNavigating)
    set_mode(RobotMode::kIdle, now, "storage fault: stopped");
}

void Robot::on_pose_log(time::Time now) {
  const auto T = T_map_base();
  const auto rpy = geometry::rpy_from_rotation(T.linear());
  PoseRecord r;
  r.t_s = time::to_seconds(now);
  r.x = T.translation().x();
  r.y = T.translation().y();
  r.z = T.translation().z();
  r.roll = rpy.roll;
  r.pitch = rpy.pitch;
  r.yaw = rpy.yaw;
  r.vx = intake_.encoder_twist().vx;
  r.wz = intake_.encoder_twist().wz;
  offer(std::move(r));
}

void Robot::apply(std::uint64_t id, const Command& command, time::Time now) {
  refusal_.reset();
  applying_ = true;
  apply_command(command, now);
  applying_ = false;
  publish_outcome({id, !refusal_, refusal_.value_or(""), time::to_seconds(now)});
}

void Robot::publish_outcome(const CommandOutcome& outcome) {
  RobotHandle::OutcomeFn done;
  std::vector<RobotHandle::OutcomeFn> subs;
  {
    std::lock_guard lock(shared_->mutex);
    const auto it = shared_->pending_outcomes.find(outcome.id);
    if (it == shared_->pending_outcomes.end()) return;  // untracked: nobody asked
    done = std::move(it->second);
    shared_->pending_outcomes.erase(it);
    for (const auto& [sub, fn] : shared_->outcome_subs) subs.push_back(fn);
  }
  done(outcome);
  for (const auto& fn : subs) fn(outcome);
}

void Robot::refuse(std::string kind, std::string message, time::Time now) {
  if (applying_ && !refusal_) refusal_ = message;
  emit(EventLevel::kWarning, std::move(kind), std::move(message), now);
}

void Robot::apply_command(const Command& command, time::Time now) {
  if (refused_by_mission(command, now)) return;
  std::visit(
      [&](const auto& c) {
        using T = std::decay_t<decltype(c)>;
        if constexpr (std::is_same_v<T, EStop>) {
          motion_.stop();
          navigator_->cancel(navigation::NavOutcome::kEStopped, time::to_seconds(now),
                             "emergency stop");
          mission_->abort("emergency stop", time::to_seconds(now));
          cancel_ordering("emergency stop", now);
          abort_sampling("emergency stop", now);
          if (lift_) lift_->estop(now);
          if (mode_ != RobotMode::kEStop) set_mode(RobotMode::kEStop, now, "emergency stop");
        } else if constexpr (std::is_same_v<T, ReleaseEStop>) {
          if (mode_ == RobotMode::kEStop) {
            if (lift_) lift_->home(now);  // the lift re-homes before anything moves again
            set_mode(RobotMode::kIdle, now, "emergency stop released");
          }
        } else if constexpr (std::is_same_v<T, SetDemo>) {
          if (mode_ == RobotMode::kEStop || mode_ == RobotMode::kSampling) {
            refuse("command", std::string("demo refused: the robot is ") + to_string(mode_), now);
          } else if (c.enabled && !demo_) {
            refuse("command", "demo refused: the site has no demo route", now);
          } else if (const auto lift = motion_forbidden(); c.enabled && !lift.empty()) {
            refuse("command", "demo refused: " + lift, now);
          } else {
            navigator_->cancel(navigation::NavOutcome::kCancelled, time::to_seconds(now),
                               c.enabled ? "the demo route started" : "stopped");
            set_mode(c.enabled ? RobotMode::kDemo : RobotMode::kIdle, now,
                     c.enabled ? "demo started" : "demo stopped");
          }
        } else if constexpr (std::is_same_v<T, Teleop>) {
          if (mode_ == RobotMode::kEStop || mode_ == RobotMode::kSampling) {
            // No event: teleop streams at 10+ Hz.
            if (!refusal_)
              refusal_ = std::string("teleop refused: the robot is ") + to_string(mode_);
            return;
          }
          if (const auto lift = motion_forbidden();
              !lift.empty() && (c.twist.vx != 0.0 || c.twist.wz != 0.0)) {
            if (!refusal_) refusal_ = "teleop refused: " + lift;
            return;
          }
          // The operator takes over from the navigator.
          navigator_->cancel(navigation::NavOutcome::kCancelled, time::to_seconds(now),
                             "teleop took over");
          teleop_twist_ = c.twist;
          teleop_stamp_ = now;
          if (mode_ != RobotMode::kTeleop) set_mode(RobotMode::kTeleop, now, "teleop");
        } else if constexpr (std::is_same_v<T, Sample>) {
          start_sampling(c, now);
        } else if constexpr (std::is_same_v<T, NavigateTo>) {
          std::string why;
          if (mode_ == RobotMode::kEStop || mode_ == RobotMode::kSampling) {
            why = std::string("the robot is ") + to_string(mode_);
          } else if (const auto lift = motion_forbidden(); !lift.empty()) {
            why = lift;
          } else if (begin_navigation(c, now, &why)) {
            return;
          }
          refuse("navigation", "navigation refused: " + why, now);
        } else if constexpr (std::is_same_v<T, CancelNavigation>) {
          stop_navigation("cancelled by the operator", now);
        } else if constexpr (std::is_same_v<T, AddObstacle>) {
          obstacles_.push_back(c);
          rebuild_costmap(now, std::to_string(obstacles_.size()) + " run-time obstacle(s)");
        } else if constexpr (std::is_same_v<T, ClearObstacles>) {
          obstacles_.clear();
          rebuild_costmap(now, "run-time obstacles cleared");
        } else if constexpr (std::is_same_v<T, StartMission>) {
          start_mission(c, now);
        } else if constexpr (std::is_same_v<T, PauseMission>) {
          std::string why;
          if (!mission_->pause(time::to_seconds(now), &why))
            refuse("mission", "pause refused: " + why, now);
        } else if constexpr (std::is_same_v<T, ResumeMission>) {
          std::string why;
          if (mode_ == RobotMode::kEStop) {
            why = "the emergency stop is engaged";
          } else {
            // The operator may have driven it while paused: stand first.
            if (mode_ == RobotMode::kTeleop) set_mode(RobotMode::kIdle, now, "mission resumed");
            if (mission_->resume(mission_inputs(now, std::nullopt), &why)) return;
          }
          refuse("mission", "resume refused: " + why, now);
        } else if constexpr (std::is_same_v<T, TeachRing>) {
          teach_ring(c, now);
        } else if constexpr (std::is_same_v<T, EditSite>) {
          edit_site(c, now);
        } else if constexpr (std::is_same_v<T, Note>) {
          emit(c.level, c.kind, c.message, now);
        } else if constexpr (std::is_same_v<T, MoveLift>) {
          move_lift(c, now);
        } else if constexpr (std::is_same_v<T, AbortMission>) {
          if (cancel_ordering(c.why, now)) return;
          if (!mission_->active())
            return refuse("mission", "abort refused: no mission is running", now);
          mission_->abort(c.why, time::to_seconds(now));
        }
      },
      command);
}

std::string Robot::closure_refusal() const {
  if (mode_ == RobotMode::kEStop || mode_ == RobotMode::kSampling ||
      mode_ == RobotMode::kNavigating)
    return std::string("the robot is ") + to_string(mode_);
  if (!sampling_ || devices_->analyzers().empty()) return "this robot has no lift or no analyzers";
  if (std::abs(intake_.encoder_twist().vx) > 0.02 || std::abs(intake_.encoder_twist().wz) > 0.02)
    return "the robot is moving";
  if (!lift_->home_locked()) return std::string("the lift is ") + lift::to_string(lift_->state());
  return "";
}

bool Robot::begin_closure(const ClosureStart& closure, time::Time now, std::string* why) {
  std::string refused = closure_refusal();
  if (refused.empty() && sampling_->start(closure, now, &refused)) {
    set_mode(RobotMode::kSampling, now, "sampling ring " + closure.ring);
    return true;
  }
  if (why != nullptr) *why = refused;
  return false;
}

void Robot::start_sampling(const Sample& cmd, time::Time now) {
  auto refuse = [&](const std::string& why) {
    Robot::refuse("sampling", "sampling refused: " + why, now);
  };
  if (const auto why = closure_refusal(); !why.empty()) return refuse(why);
  // The chamber centre (tcp) from the estimate; the nearest ring, or the named one.
  const auto T_map_tcp = frames_.lookup("map", "tcp");
  const geometry::Vec3 p_map_tcp = T_map_tcp ? geometry::Vec3(T_map_tcp->translation())
                                             : geometry::Vec3(T_map_base().translation());
  const site::Ring* ring = nullptr;
  double best = std::numeric_limits<double>::max();
  for (const auto& r : site_.rings) {
    const double d = std::hypot(r.p_map.x() - p_map_tcp.x(), r.p_map.y() - p_map_tcp.y());
    if ((cmd.ring.empty() || r.name == cmd.ring) && d < best) {
      best = d;
      ring = &r;
    }
  }
  if (ring == nullptr)
    return refuse(cmd.ring.empty() ? "the site has no rings" : "no ring named '" + cmd.ring + "'");
  if (best > params_.sampling.max_tcp_ring_distance_m) {
    std::ostringstream m;
    m << "ring " << ring->name << " is " << best << " m from the chamber (at most "
      << params_.sampling.max_tcp_ring_distance_m << " m)";
    return refuse(m.str());
  }
  ClosureStart c;
  c.ring = ring->name;
  c.run_key =
      "sample-" + std::to_string(now.count() / 1000000) + "-" + std::to_string(++runs_started_);
  c.visit_key = c.run_key + "-" + ring->name;
  c.tcp_error_m = best;
  // The run's row first: the visit refers to it.
  offer(RunRecord{c.run_key, site_.name, "", "running", "sampling ring " + ring->name, false});
  std::string why;
  if (!begin_closure(c, now, &why)) {
    offer(RunRecord{c.run_key, site_.name, "", "failed", why, true});
    return refuse(why);
  }
  standalone_run_ = c.run_key;
}

void Robot::end_standalone_run(const ClosureOutcome& outcome, time::Time now) {
  offer(RunRecord{standalone_run_, site_.name, "", outcome.completed ? "completed" : "failed",
                  outcome.completed ? "sampled " + outcome.ring : outcome.message, true});
  standalone_run_.clear();
  if (outcome.completed && mode_ == RobotMode::kIdle)
    emit(EventLevel::kInfo, "sampling", "sampling " + outcome.ring + " done, chamber up and locked",
         now);
}

void Robot::abort_sampling(const std::string& why, time::Time now) {
  if (!sampling_ || !sampling_->active()) return;
  sampling_->abort(why, now);
  if (mode_ == RobotMode::kSampling) set_mode(RobotMode::kIdle, now, "sampling aborted");
}

void Robot::start_mission(const StartMission& cmd, time::Time now) {
  // A requested run key is named, so that whoever asked (the scheduler)
  // can tell its refusal from another's.
  auto refuse = [&](const std::string& why) {
    Robot::refuse(
        "mission",
        "mission refused: " + why + (cmd.run_key.empty() ? "" : " [run " + cmd.run_key + "]"), now);
  };
  const auto& spec = cmd.spec;
  // Before anything is touched: a second start must not stop the running
  // mission's navigation, nor label its records with its schedule.
  if (mission_->active())
    return refuse("a mission is running (run " + mission_->run()->run_key + ")");
  if (mode_ == RobotMode::kEStop || mode_ == RobotMode::kSampling)
    return refuse(std::string("the robot is ") + to_string(mode_));
  if (!sampling_ || devices_->analyzers().empty())
    return refuse("this robot has no lift or no analyzers");
  if (!spec.site.empty() && spec.site != site_.name)
    return refuse("the mission is for site '" + spec.site + "', the robot is on '" + site_.name +
                  "'");
  for (const auto& name : spec.rings)
    if (site_.find_ring(name) == nullptr)
      return refuse("no ring named '" + name + "' on site '" + site_.name + "'");
  if (ordering_) return refuse("another mission's rings are being planned");
  // The tour is planned first when its order or its price needs it; then
  // this runs again with the legs' planned costs.
  std::optional<mission::TourCosts> planned = std::exchange(planned_tour_, std::nullopt);
  const bool check_battery = intake_.battery().stamp.count() > 0;
  if (!planned && !spec.rings.empty() &&
      ((spec.optimise_order && spec.rings.size() > 1) || check_battery))
    return plan_tour(cmd, now);
  // The battery check: rings are dropped from the end until what is left
  // fits above the low-battery threshold; none fitting is a refusal.
  mission::MissionSpec run_spec = spec;
  if (check_battery) {
    const auto& mp = params_.mission;
    const double available_wh =
        (intake_.battery().state_of_charge - mp.low_battery_fraction) * mp.battery_capacity_wh;
    const geometry::Vec2 start = T_map_base().translation().head<2>();
    auto need = [&](const mission::MissionSpec& s) {
      std::vector<geometry::Vec2> at;
      for (const auto& name : s.rings) at.push_back(site_.find_ring(name)->p_map);
      return mission::estimate_energy_wh(s, at, start, mp, planned ? &*planned : nullptr);
    };
    const double full_wh = need(run_spec);
    while (!run_spec.rings.empty() && need(run_spec) > available_wh) run_spec.rings.pop_back();
    char text[240];
    if (run_spec.rings.empty()) {
      std::snprintf(text, sizeof text,
                    "the battery (%.0f %%) has %.0f Wh above the low-battery threshold; not even "
                    "the first ring fits (the whole mission needs about %.0f Wh)",
                    100.0 * intake_.battery().state_of_charge, std::max(0.0, available_wh),
                    full_wh);
      return refuse(text);
    }
    if (run_spec.rings.size() < spec.rings.size()) {
      std::snprintf(text, sizeof text,
                    "mission shortened to its first %zu of %zu rings: it needs about %.0f Wh "
                    "(%s), the battery (%.0f %%) has %.0f Wh above the low-battery threshold",
                    run_spec.rings.size(), spec.rings.size(), full_wh,
                    planned ? "planned paths" : "straight lines",
                    100.0 * intake_.battery().state_of_charge, available_wh);
      emit(EventLevel::kWarning, "mission", text, now);
    }
  }
  // The mission takes over from the demo route, teleop or a navigation.
  stop_navigation("a mission started", now);
  if (mode_ == RobotMode::kDemo || mode_ == RobotMode::kTeleop)
    set_mode(RobotMode::kIdle, now, "a mission started");
  const std::string run_key = !cmd.run_key.empty()
                                  ? cmd.run_key
                                  : "mission-" + std::to_string(now.count() / 1000000) + "-" +
                                        std::to_string(++runs_started_);
  std::string why;
  mission_schedule_id_ = cmd.schedule_id;
  if (!mission_->start(run_spec, run_key, mission_inputs(now, std::nullopt), &why)) refuse(why);
}

// Every leg of the tour planned on the planning worker (never the loop),
// for the ring order and the battery check. To optimise the order: from
// the start to each ring's staging pose, between staging poses and back,
// the cheapest order by mission::best_ring_order; else the given order's
// legs and each ring's way back (a shortened mission returns from there).
// A staging pose's heading depends on the approach: each ring's is the one
// planned from the start (optimised) or from the ring before (given).
// start_mission then runs again with the costs, in the order it will go.
void Robot::plan_tour(const StartMission& cmd, time::Time now) {
  ordering_ = true;
  const auto generation = ++ordering_generation_;
  const geometry::Isometry3 T = T_map_base();
  const geometry::Pose2 start{T.translation().x(), T.translation().y(),
                              std::atan2(T.linear()(1, 0), T.linear()(0, 0))};
  std::vector<geometry::Vec2> rings;
  for (const auto& name : cmd.spec.rings) rings.push_back(site_.find_ring(name)->p_map);
  const std::size_t n = rings.size();
  const bool optimise = cmd.spec.optimise_order && n > 1;
  const bool back = cmd.spec.return_to_start;
  const std::size_t plans = optimise ? n * n + (back ? n : 0) : n + (back ? n : 0);
  emit(EventLevel::kInfo, "mission",
       std::string(optimise ? "ordering " : "pricing the tour of ") + std::to_string(n) +
           " rings by planned path cost (" + std::to_string(plans) + " plans)",
       now);
  planning_->post([this, cmd, start, rings, map = costmap_, generation, optimise, back] {
    const auto t0 = std::chrono::steady_clock::now();
    const std::size_t n = rings.size();
    mission::TourCosts costs(n + 1, std::vector<double>(n + 1, mission::kUnreachable));
    std::vector<std::optional<geometry::Pose2>> staging(n);
    auto plan = [&](const geometry::Pose2& from, std::size_t to) {
      const auto o = planning_->plan_in_work({from, {}, rings[to], map});
      return std::pair{o.ok() ? o.cost_m : mission::kUnreachable,
                       o.status != planning::PlanStatus::kGoalInCollision
                           ? std::optional<geometry::Pose2>(o.goal)
                           : std::nullopt};
    };
    auto plan_back = [&](std::size_t from) {
      if (!staging[from]) return mission::kUnreachable;
      const auto o = planning_->plan_in_work({*staging[from], start, std::nullopt, map});
      return o.ok() ? o.cost_m : mission::kUnreachable;
    };
    if (optimise) {
      for (std::size_t j = 0; j < n; ++j) std::tie(costs[0][j + 1], staging[j]) = plan(start, j);
      for (std::size_t i = 0; i < n; ++i)
        for (std::size_t j = 0; j < n; ++j)
          if (i != j && staging[i]) costs[i + 1][j + 1] = plan(*staging[i], j).first;
    } else {
      std::optional<geometry::Pose2> from = start;
      for (std::size_t j = 0; j < n; ++j) {
        if (!from) break;  // the legs after an unplannable ring are priced by straight lines
        std::tie(costs[j][j + 1], staging[j]) = plan(*from, j);
        from = staging[j];
      }
    }
    if (back)
      for (std::size_t i = 0; i < n; ++i) costs[i + 1][0] = plan_back(i);
    mission::RingOrder best;
    if (optimise) {
      best = mission::best_ring_order(costs, back);
    } else {
      for (std::size_t k = 0; k < n; ++k) best.order.push_back(static_cast<int>(k));
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    executor_.post([this, cmd, best, costs, generation, seconds, optimise] {
      if (generation != ordering_generation_) return;  // aborted meanwhile
      ordering_ = false;
      StartMission ordered = cmd;
      ordered.spec.optimise_order = false;
      ordered.spec.rings.clear();
      std::string names;
      // The costs in the order it will go: 0 the start, k its k-th ring.
      const std::size_t n = best.order.size();
      mission::TourCosts in_order(n + 1, std::vector<double>(n + 1, mission::kUnreachable));
      auto index = [&](std::size_t k) { return k == 0 ? 0 : best.order[k - 1] + 1; };
      for (std::size_t i = 0; i <= n; ++i)
        for (std::size_t j = 0; j <= n; ++j)
          in_order[i][j] =
              costs[static_cast<std::size_t>(index(i))][static_cast<std::size_t>(index(j))];
      for (const int k : best.order) {
        ordered.spec.rings.push_back(cmd.spec.rings[static_cast<std::size_t>(k)]);
        names += (names.empty() ? "" : " ") + ordered.spec.rings.back();
      }
      const auto now = clock_.now();
      if (optimise) {
        char text[200];
        std::snprintf(text, sizeof text,
                      "about %.1f m of planned travel (as given %.1f m; %s, planned in %.1f s)",
                      best.cost, best.given_cost, best.exact ? "exact" : "heuristic", seconds);
        emit(EventLevel::kInfo, "mission", "ring order " + names + ": " + text, now);
      }
      planned_tour_ = std::move(in_order);
      start_mission(ordered, now);
    });
  });
}

bool Robot::cancel_ordering(const std::string& why, time::Time now) {
  if (!ordering_) return false;
  ordering_ = false;
  ++ordering_generation_;
  emit(EventLevel::kWarning, "mission",
       "mission not started: " + why + " while its tour was being planned", now);
  return true;
}

void Robot::watch_imu(time::Time now) {
  if (devices_->imu() == nullptr) return;
  if (!imu_watch_from_) imu_watch_from_ = now;  // the first sample has until the timeout
  const double silent_s =
      time::to_seconds(now - intake_.last_imu_arrival().value_or(*imu_watch_from_));
  const bool lost = silent_s > params_.watchdog.imu_timeout_s;
  if (lost == imu_lost_) return;
  imu_lost_ = lost;
  if (!lost) {
    emit(EventLevel::kInfo, "imu", "IMU samples again: motion allowed", now);
    return;
  }
  char text[200];
  std::snprintf(text, sizeof text,
                "no IMU sample for %.2f s: the pose cannot follow the tracks, stopped", silent_s);
  emit(EventLevel::kError, "imu", text, now);
  const double now_s = time::to_seconds(now);
  mission_->fail(std::string("IMU lost: ") + text, now_s);
  if (navigator_->active())
    navigator_->cancel(navigation::NavOutcome::kCancelled, now_s, "IMU lost");
  if (mode_ == RobotMode::kNavigating || mode_ == RobotMode::kDemo || mode_ == RobotMode::kTeleop)
    set_mode(RobotMode::kIdle, now, "IMU lost: stopped");
}

std::string Robot::motion_forbidden() const {
  if (imu_lost_) return "the IMU sends no samples: the pose cannot follow the tracks";
  if (!lift_) return "";
  // Homing and raising end locked by themselves (the tracks wait for them);
  // a chamber down or a faulted lift stays so until someone acts or the
  // lift's own fault retry homes it (LiftParams::fault_retries).
  const auto s = lift_->state();
  if (s == lift::LiftState::kLowering || s == lift::LiftState::kContact ||
      s == lift::LiftState::kSealed)
    return std::string("the chamber is down (lift ") + lift::to_string(s) + "): raise it first";
  if (s == lift::LiftState::kFault) return "the lift has a fault: home it first";
  return "";
}

void Robot::move_lift(const MoveLift& cmd, time::Time now) {
  const std::string what = std::string("lift ") + to_string(cmd.action);
  std::string why;
  const bool moving =
      std::abs(intake_.encoder_twist().vx) > 0.02 || std::abs(intake_.encoder_twist().wz) > 0.02;
  if (!lift_) {
    why = "this robot has no lift";
  } else if (mission_->active()) {
    why = "a mission is running (run " + mission_->run()->run_key + ")";
  } else if (mode_ != RobotMode::kIdle) {
    why = std::string("the robot is ") + to_string(mode_) + " (maintenance needs it idle)";
  } else if (moving) {
    why = "the robot is moving";
  } else {
    const bool started = cmd.action == MoveLift::Action::kHome    ? lift_->home(now, &why)
                         : cmd.action == MoveLift::Action::kLower ? lift_->lower(now, moving, &why)
                                                                  : lift_->raise(now, &why);
    if (started) return emit(EventLevel::kInfo, "lift", what + " (maintenance)", now);
  }
  refuse("lift", what + " refused: " + why, now);
}

void Robot::teach_ring(const TeachRing& cmd, time::Time now) {
  auto refuse = [&](const std::string& why) {
    Robot::refuse("teach", "ring " + cmd.name + " not taught: " + why, now);
  };
  if (mode_ == RobotMode::kEStop) return refuse("the emergency stop is engaged");
  if (mission_->active() && mission_->run()->state != mission::MissionState::kPaused)
    return refuse("a mission is running (pause it first)");
  // Only an RTK-fixed estimate is good to the centimetre the collar needs.
  if (!rtk_fixed()) {
    std::ostringstream m;
    m << "RTK is not fixed (carrier solution "
      << (intake_.last_pvt() ? (intake_.last_pvt()->carr_soln == 1 ? "float" : "none") : "none yet")
      << (estimate_ && !estimate_->gnss_ok ? ", no fix fused recently" : "") << ")";
    return refuse(m.str());
  }
  // Where the chamber would come down, by the aligner's model of it: it
  // hangs plumb from the gimbal pivot, so on tilted ground it lands under
  // the pivot, not where the rigid tcp frame points (centimetres on bumps).
  const auto& a = params_.navigation.aligner;
  const geometry::Vec3 p =
      a.gravity_correction
          ? geometry::Vec3(T_map_base() * geometry::Vec3(a.tcp_offset_x_m, 0.0,
                                                         cmd.collar_height_m + a.pivot_above_rim_m))
          : geometry::Vec3(T_map_base() * geometry::Vec3(a.tcp_offset_x_m, 0.0, 0.0));
  site::Ring ring;
  ring.name = cmd.name;
  ring.p_map = p.head<2>();
  ring.collar_height_m = cmd.collar_height_m;
  ring.inner_diameter_m = cmd.inner_diameter_m;
  site::Ring* it = site_.find_ring(cmd.name);
  const bool moved = it != nullptr;
  if (moved) {
    it->p_map = ring.p_map;
    it->collar_height_m = ring.collar_height_m;
    it->inner_diameter_m = ring.inner_diameter_m;
  } else {
    site_.rings.push_back(ring);
  }
  publish_site();
  const auto geo = ltp_.to_wgs84(geometry::Vec3(ring.p_map.x(), ring.p_map.y(), 0.0));
  offer(RingRecord{site_.name, ring.name, ring.p_map.x(), ring.p_map.y(), geo.lat_deg, geo.lon_deg,
                   ring.collar_height_m, ring.inner_diameter_m, intake_.last_pvt()->carr_soln,
                   estimate_->position_sigma_m});
  char text[200];
  std::snprintf(text, sizeof text, "ring %s %s at (%.3f, %.3f) m (RTK fixed, sigma %.3f m)",
                ring.name.c_str(), moved ? "taught again" : "taught", ring.p_map.x(),
                ring.p_map.y(), estimate_->position_sigma_m);
  emit(EventLevel::kInfo, "teach", text, now);
  rebuild_costmap(now, "ring " + ring.name + " taught");  // its collar is a no-go disc from now on
}

void Robot::edit_site(const EditSite& cmd, time::Time now) {
  using Action = EditSite::Action;
  const std::string what = cmd.action == Action::kPutRing ? "ring " + cmd.ring.name + " put"
                           : cmd.action == Action::kRetireRing
                               ? "ring " + cmd.ring.name + " retired"
                               : "no-go zones replaced";
  auto refuse = [&](const std::string& why) {
    Robot::refuse("site", "site edit refused (" + what + "): " + why, now);
  };
  // The costmap under a path being followed must not change beneath it.
  if (mission_->active() && mission_->run()->state != mission::MissionState::kPaused)
    return refuse("a mission is running (pause it first)");
  if (navigator_->active()) return refuse("the robot is navigating (cancel it first)");
  if (cmd.action == Action::kRetireRing && mission_->active()) {
    const auto& rings = mission_->run()->spec.rings;
    if (std::find(rings.begin(), rings.end(), cmd.ring.name) != rings.end())
      return refuse("the paused mission (run " + mission_->run()->run_key + ") visits it");
  }
  site::Site edited = site_;
  if (auto why = apply_site_edit(cmd, edited); !why.empty()) return refuse(why);
  if (auto errors = edited.validate(); !errors.empty())
    return refuse(common::join_errors("site", errors));
  if (auto why = mapping::Costmap::size_refusal(edited, params_.costmap); !why.empty())
    return refuse(why);
  site_ = std::move(edited);
  publish_site();
  offer(SiteEditRecord{site_.name, cmd});
  emit(EventLevel::kInfo, "site", what, now);
  rebuild_costmap(now, what);
}

void Robot::publish_site() {
  if (perception_) perception_->set_rings(site_.rings);  // sightings of new rings are named
  std::lock_guard lock(shared_->mutex);
  shared_->rings.clear();
  for (const auto& r : site_.rings) shared_->rings[r.name] = r.p_map;
  shared_->site = std::make_shared<const site::Site>(site_);
}

mission::MissionInputs Robot::mission_inputs(time::Time now,
                                             std::optional<ClosureOutcome> closure) const {
  mission::MissionInputs in;
  in.now_s = time::to_seconds(now);
  in.T_map_base = geometry::to_pose2(T_map_base());
  in.rtk_fixed = rtk_fixed();
  if (estimate_) in.position_sigma_m = estimate_->position_sigma_m;
  if (intake_.battery().stamp.count() > 0) in.battery_fraction = intake_.battery().state_of_charge;
  in.perception = perception_ != nullptr;
  const auto& st = navigator_->status();
  in.nav_active = navigator_->active();
  in.nav_phase = st.phase;
  in.nav_outcome = st.outcome;
  in.nav_message = st.message;
  in.targeting = st.targeting;
  in.tcp_error_m = st.tcp_error_m;
  in.staging_time_s = st.staging_time_s;
  in.closure_active = sampling_ && sampling_->active();
  in.closure = std::move(closure);
  return in;
}

MissionTelemetry Robot::mission_telemetry(time::Time now) const {
  MissionTelemetry m;
  const auto* run = mission_->run();
  if (run == nullptr) return m;
  m.state = mission::to_string(run->state);
  m.run_key = run->run_key;
  m.name = run->spec.name;
  m.message = run->message;
  if (!mission::is_final(run->state) && run->current < run->visits.size())
    m.current = static_cast<int>(run->current);
  m.elapsed_s = (run->ended_s >= 0.0 ? run->ended_s : time::to_seconds(now)) - run->started_s;
  for (const auto& v : run->visits) {
    MissionRingTelemetry r;
    r.ring = v.ring;
    r.status =
        v.status == mission::VisitStatus::kPending ? "pending" : mission::to_string(v.status);
    r.attempts = v.attempts;
    r.reseated = v.reseated;
    r.reached = v.reached;
    r.sealed = v.sealed;
    r.targeting = v.targeting;
    r.placement_error_m = v.placement_error_m;
    r.staging_time_s = v.staging_time_s;
    for (const auto& f : v.fluxes) {
      (f.gas == gas::Gas::kCo2   ? r.co2_flux
       : f.gas == gas::Gas::kCh4 ? r.ch4_flux
                                 : r.n2o_flux) = f.flux;
    }
    if (!v.faults.empty()) r.fault = v.faults.back();
    m.rings.push_back(std::move(r));
  }
  return m;
}

bool Robot::refused_by_mission(const Command& command, time::Time now) {
  if (!mission_->active()) return false;
  const bool paused = mission_->run()->state == mission::MissionState::kPaused;
  if (std::holds_alternative<Teleop>(command)) {  // no event: teleop streams
    if (!paused && !refusal_)
      refusal_ = "teleop refused: mission " + mission_->run()->run_key + " owns the robot";
    return !paused;
  }
  const char* what = std::holds_alternative<SetDemo>(command)            ? "demo"
                     : std::holds_alternative<Sample>(command)           ? "sample"
                     : std::holds_alternative<NavigateTo>(command)       ? "navigate"
                     : std::holds_alternative<CancelNavigation>(command) ? "cancel navigation"
                                                                         : nullptr;
  if (what == nullptr) return false;
  refuse("command",
         std::string(what) + " refused: mission " + mission_->run()->run_key +
             " owns the robot (pause or abort it first)",
         now);
  return true;
}

navigation::NavInputs Robot::navigation_inputs(time::Time now) const {
  navigation::NavInputs in;
  in.now_s = time::to_seconds(now);
  in.T_map_base = geometry::to_pose2(T_map_base());
  in.T_odom_base = *frames_.lookup("odom", "base_link");
  in.T_odom_map = *frames_.lookup("odom", "map");
  in.costmap = costmap_;
  in.sightings = sightings_;
  return in;
}

bool Robot::begin_navigation(const NavigateTo& cmd, time::Time now, std::string* why) {
  auto refuse = [&](std::string text) {
    if (why != nullptr) *why = std::move(text);
    return false;
  };
  if (imu_lost_) return refuse(motion_forbidden());
  navigation::NavGoal goal;
  goal.align = cmd.align;
  if (!cmd.ring.empty()) {
    const site::Ring* it = site_.find_ring(cmd.ring);
    if (it == nullptr) return refuse("no ring named '" + cmd.ring + "'");
    goal.ring = it->name;
    goal.p_map_ring = it->p_map;
    goal.collar_height_m = it->collar_height_m;
  } else if (cmd.pose) {
    goal.pose = *cmd.pose;
  } else {
    return refuse("no goal");
  }
  // Still where a closure ended (the chamber was over its collar): leave
  // straight back first; the map estimate may have moved while it stood.
  if (closure_ended_odom_ &&
      (localization_.T_odom_base().translation().head<2>() - *closure_ended_odom_).norm() < 0.05)
    goal.back_out_first_m = params_.navigation.after_closure_backout_m;
  closure_ended_odom_.reset();
  sightings_.clear();
  navigator_->start(goal, navigation_inputs(now));
  set_mode(
      RobotMode::kNavigating, now,
      goal.ring.empty() ? std::string("navigating to a pose") : "navigating to ring " + goal.ring);
  return true;
}

void Robot::stop_navigation(const std::string& why, time::Time now) {
  if (!navigator_->active()) return;
  navigator_->cancel(navigation::NavOutcome::kCancelled, time::to_seconds(now), why);
  if (mode_ == RobotMode::kNavigating)
    set_mode(RobotMode::kIdle, now, "navigation stopped: " + why);
}

// The costmap with the run-time obstacle layer, rebuilt on the planning
// worker (inflating a large site takes tens of milliseconds, too long for
// the loop) and swapped in on the loop; only the newest rebuild lands.
void Robot::rebuild_costmap(time::Time now, const std::string& why) {
  const auto generation = ++costmap_generation_;
  // From the site as it is now: a moved or retired ring leaves no collar
  // behind, and an edited zone no trace of its old outline.
  auto site = std::make_shared<const site::Site>(site_);
  const auto obstacles = obstacles_;
  emit(EventLevel::kInfo, "costmap", why + ": rebuilding the costmap", now);
  planning_->post([this, site, obstacles, generation] {
    auto map = std::make_shared<mapping::Costmap>(
        mapping::Costmap::from_site(*site, params_.costmap, params_.footprint));
    for (const auto& o : obstacles) map->add_obstacle_disc(o.p_map, o.radius_m);
    map->update();
    std::shared_ptr<const mapping::Costmap> snapshot = std::move(map);
    executor_.post([this, snapshot, generation] {
      if (generation != costmap_generation_) return;  // a newer one is on its way
      costmap_ = snapshot;
      std::lock_guard lock(shared_->mutex);
      shared_->costmap = snapshot;
    });
  });
}

void Robot::publish_navigation_path() {
  published_path_seq_ = navigator_->status().path_seq;
  std::lock_guard lock(shared_->mutex);
  shared_->navigation_path = navigator_->path();
  shared_->navigation_path_seq = published_path_seq_;
}

void Robot::on_imu(time::Time now) {
  intake_.poll_imu(now);
  // Right after the poll: a loop that stalled finds the samples the device
  // queued meanwhile, so only a device that truly went quiet trips it.
  watch_imu(now);
  // odom -> base_link follows the odometry at the IMU rate; map -> odom
  // moves only with the position UKF's output (on_localization).
  frames_.set_dynamic("odom", "base_link", localization_.T_odom_base());
}

void Robot::on_gnss(time::Time now) {
  if (intake_.poll_gnss(now))
    emit(EventLevel::kWarning, "localization",
         "position estimate restarted from RTK: every fixed epoch had failed the gate", now);
}

void Robot::on_gas(time::Time /*now*/) {
  for (auto* a : devices_->analyzers()) {
    const auto rec = a->poll();
    if (rec && sampling_) sampling_->on_record(a->model(), *rec);
  }
}

void Robot::set_mode(RobotMode mode, time::Time now, const std::string& why) {
  mode_ = mode;
  emit(mode == RobotMode::kEStop ? EventLevel::kWarning : EventLevel::kInfo, "mode",
       std::string("mode ") + to_string(mode) + ": " + why, now);
}

void Robot::emit(EventLevel level, std::string kind, std::string message, time::Time now) {
  outbox_.emit(level, std::move(kind), std::move(message), now);
}

void Robot::offer(Record record) { outbox_.offer(std::move(record)); }

}  // namespace we::runtime
