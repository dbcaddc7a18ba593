#include "robot/runtime/robot.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "robot/runtime/robot_shared.hpp"

namespace we::runtime {

const char* to_string(RobotMode mode) {
  switch (mode) {
    case RobotMode::kIdle: return "idle";
    case RobotMode::kDemo: return "demo";
    case RobotMode::kTeleop: return "teleop";
    case RobotMode::kEStop: return "estop";
  }
  return "unknown";
}

const char* to_string(EventLevel level) {
  switch (level) {
    case EventLevel::kInfo: return "info";
    case EventLevel::kWarning: return "warning";
    case EventLevel::kError: return "error";
  }
  return "unknown";
}

namespace {

void prefixed(std::vector<std::string>& out, const std::string& prefix, const std::vector<std::string>& in) {
  for (const auto& e : in) out.push_back(prefix + e);
}

std::string join_errors(const std::string& what, const std::vector<std::string>& errors) {
  std::string msg = what + ":";
  for (const auto& e : errors) msg += " " + e + ";";
  return msg;
}

}  // namespace

std::vector<std::string> RobotParams::validate() const {
  std::vector<std::string> errors;
  prefixed(errors, "kinematics.", kinematics.validate());
  prefixed(errors, "executor.", executor.validate());
  prefixed(errors, "demo.", demo.validate());
  prefixed(errors, "costmap.", costmap.validate(footprint));
  auto rate = [&](const char* name, double hz) {
    if (!(hz > 0.0 && hz <= 1000.0)) {
      std::ostringstream m;
      m << "rates." << name << ": must be within (0, 1000] Hz (got " << hz << ")";
      errors.push_back(m.str());
    }
  };
  rate("encoders_hz", rates.encoders_hz);
  rate("control_hz", rates.control_hz);
  rate("telemetry_hz", rates.telemetry_hz);
  rate("battery_hz", rates.battery_hz);
  rate("pose_log_hz", rates.pose_log_hz);
  auto positive = [&](const char* name, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      std::ostringstream m;
      m << name << ": must be a positive number (got " << v << ")";
      errors.push_back(m.str());
    }
  };
  positive("teleop_timeout_s", teleop_timeout_s);
  positive("max_teleop_speed_mps", max_teleop_speed_mps);
  positive("max_teleop_yaw_rate_rps", max_teleop_yaw_rate_rps);
  return errors;
}

Robot::Robot(const RobotParams& params, const site::Site& site, std::unique_ptr<hal::DeviceSet> devices,
             time::Clock& clock, RecordSink* sink)
    : params_(params),
      site_(site),
      devices_(std::move(devices)),
      clock_(clock),
      sink_(sink),
      kinematics_(params.kinematics),
      ltp_(site.datum),
      executor_(clock, params.executor),
      shared_(std::make_shared<RobotShared>()) {
  if (auto errors = params.validate(); !errors.empty()) throw std::invalid_argument(join_errors("robot", errors));
  if (auto errors = site.validate(); !errors.empty()) throw std::invalid_argument(join_errors("site", errors));
  if (!devices_) throw std::invalid_argument("robot: no devices");

  for (const auto& f : params.frames) frames_.set_static(f.parent, f.child, f.T_parent_child);
  // REP-105: odom starts where the robot starts; map -> odom carries the
  // start pose until a global estimate (position UKF) corrects it.
  frames_.set_dynamic("map", "odom", geometry::to_isometry(site.start_pose));
  frames_.set_dynamic("odom", "base_link", geometry::Isometry3::Identity());

  if (site.demo_route.size() >= 2) demo_.emplace(params.demo, site.demo_route);
  costmap_ = std::make_shared<const mapping::Costmap>(mapping::Costmap::from_site(site, params.costmap, params.footprint));

  {
    std::lock_guard lock(shared_->mutex);
    shared_->executor = &executor_;
    shared_->max_teleop_speed_mps = params.max_teleop_speed_mps;
    shared_->max_teleop_yaw_rate_rps = params.max_teleop_yaw_rate_rps;
    shared_->post_to_loop = [this](const Command& c) {
      executor_.post([this, c] { apply(c, clock_.now()); });
    };
    shared_->latest.simulated = devices_->simulated();
    shared_->costmap = costmap_;
  }
  add_tasks();
  const auto now = clock_.now();
  if (params.demo_on_start && demo_) {
    set_mode(RobotMode::kDemo, now, "demo route on start");
  } else {
    emit(EventLevel::kInfo, "mode", "robot idle", now);
  }
  on_telemetry(now);
}

Robot::~Robot() {
  stop();
  std::lock_guard lock(shared_->mutex);
  shared_->post_to_loop = nullptr;
  shared_->executor = nullptr;
}

RobotHandle Robot::handle() const { return RobotHandle(shared_); }

void Robot::add_tasks() {
  // Order matters for ticks due at the same instant: world first, then
  // sensors, then control, then outputs.
  if (devices_->step_rate_hz() > 0.0) {
    executor_.add_task("sim.step", devices_->step_rate_hz(), [this](time::Time now) { devices_->step(now); });
  }
  executor_.add_task("drive.encoders", params_.rates.encoders_hz, [this](time::Time now) { on_encoders(now); });
  executor_.add_task("control", params_.rates.control_hz, [this](time::Time now) { on_control(now); });
  executor_.add_task("battery", params_.rates.battery_hz, [this](time::Time now) { on_battery(now); });
  executor_.add_task("telemetry", params_.rates.telemetry_hz, [this](time::Time now) { on_telemetry(now); });
  executor_.add_task("log.poses", params_.rates.pose_log_hz, [this](time::Time now) { on_pose_log(now); });
}

void Robot::start() {
  if (thread_.joinable()) throw std::logic_error("robot: already started");
  thread_ = std::thread([this] { executor_.run(); });
}

void Robot::stop() {
  executor_.stop();
  if (thread_.joinable()) thread_.join();
  devices_->drive().stop();
}

void Robot::run_for(time::Time duration) {
  if (thread_.joinable()) throw std::logic_error("robot: run_for while the loop thread runs");
  executor_.run_for(duration);
}

geometry::Isometry3 Robot::T_map_base() const {
  return *frames_.lookup("map", "base_link");
}

void Robot::on_encoders(time::Time /*now*/) {
  auto sample = devices_->drive().poll_encoders();
  if (!sample) return;
  if (last_encoders_) {
    const double dt = time::to_seconds(sample->stamp - last_encoders_->stamp);
    if (dt > 0.0 && dt < 1.0) {
      // The controller's r/min is the mean over its window, so it holds for the whole dt.
      twist_ = kinematics_.forward(sample->left_motor_rpm, sample->right_motor_rpm);
      T_odom_base_ = kinematics::integrate(T_odom_base_, twist_, dt);
      odometry_distance_m_ += std::abs(twist_.vx) * dt;
      frames_.set_dynamic("odom", "base_link", geometry::to_isometry(T_odom_base_));
    }
  }
  last_encoders_ = sample;
}

void Robot::on_control(time::Time now) {
  kinematics::Twist2 cmd;
  switch (mode_) {
    case RobotMode::kEStop:
      rpm_cmd_ = {};
      devices_->drive().stop();
      return;
    case RobotMode::kTeleop:
      if (time::to_seconds(now - teleop_stamp_) > params_.teleop_timeout_s) {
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
  rpm_cmd_ = kinematics_.inverse(cmd);
  // Sent every tick, zero included, so the controller's watchdog stays fed.
  devices_->drive().command_motor_rpm(rpm_cmd_.left, rpm_cmd_.right);
}

void Robot::on_battery(time::Time /*now*/) {
  if (auto b = devices_->battery().poll()) battery_ = *b;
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
  t.twist = twist_;
  t.left_rpm_cmd = rpm_cmd_.left;
  t.right_rpm_cmd = rpm_cmd_.right;
  if (last_encoders_) {
    t.left_rpm = last_encoders_->left_motor_rpm;
    t.right_rpm = last_encoders_->right_motor_rpm;
  }
  t.battery = battery_;
  t.odometry_distance_m = odometry_distance_m_;
  t.demo_laps = demo_ ? demo_->laps() : 0;
  t.loop_overruns = executor_.total_overruns();
  t.records_dropped = records_dropped_;

  std::vector<RobotHandle::TelemetryFn> subs;
  {
    std::lock_guard lock(shared_->mutex);
    shared_->latest = t;
    for (const auto& [id, fn] : shared_->telemetry_subs) subs.push_back(fn);
  }
  for (const auto& fn : subs) fn(t);
  if (records_dropped_ > drops_reported_) {
    std::ostringstream m;
    m << "storage queue full: " << (records_dropped_ - drops_reported_) << " records dropped";
    drops_reported_ = records_dropped_;
    emit(EventLevel::kWarning, "storage", m.str(), now);
  }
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
  r.vx = twist_.vx;
  r.wz = twist_.wz;
  offer(std::move(r));
}

void Robot::apply(const Command& command, time::Time now) {
  std::visit(
      [&](const auto& c) {
        using T = std::decay_t<decltype(c)>;
        if constexpr (std::is_same_v<T, EStop>) {
          rpm_cmd_ = {};
          devices_->drive().stop();
          if (mode_ != RobotMode::kEStop) set_mode(RobotMode::kEStop, now, "emergency stop");
        } else if constexpr (std::is_same_v<T, ReleaseEStop>) {
          if (mode_ == RobotMode::kEStop) set_mode(RobotMode::kIdle, now, "emergency stop released");
        } else if constexpr (std::is_same_v<T, SetDemo>) {
          if (mode_ == RobotMode::kEStop) {
            emit(EventLevel::kWarning, "command", "demo ignored: emergency stop is latched", now);
          } else if (c.enabled && !demo_) {
            emit(EventLevel::kWarning, "command", "demo ignored: the site has no demo route", now);
          } else {
            set_mode(c.enabled ? RobotMode::kDemo : RobotMode::kIdle, now, c.enabled ? "demo started" : "demo stopped");
          }
        } else if constexpr (std::is_same_v<T, Teleop>) {
          if (mode_ == RobotMode::kEStop) return;  // silently: teleop streams at 10+ Hz
          teleop_twist_ = c.twist;
          teleop_stamp_ = now;
          if (mode_ != RobotMode::kTeleop) set_mode(RobotMode::kTeleop, now, "teleop");
        }
      },
      command);
}

void Robot::set_mode(RobotMode mode, time::Time now, const std::string& why) {
  mode_ = mode;
  emit(mode == RobotMode::kEStop ? EventLevel::kWarning : EventLevel::kInfo, "mode",
       std::string("mode ") + to_string(mode) + ": " + why, now);
}

void Robot::emit(EventLevel level, std::string kind, std::string message, time::Time now) {
  Event e{time::to_seconds(now), level, std::move(kind), std::move(message)};
  std::vector<RobotHandle::EventFn> subs;
  {
    std::lock_guard lock(shared_->mutex);
    for (const auto& [id, fn] : shared_->event_subs) subs.push_back(fn);
  }
  for (const auto& fn : subs) fn(e);
  offer(EventRecord{std::move(e)});
}

void Robot::offer(Record record) {
  if (sink_ != nullptr && !sink_->offer(std::move(record))) ++records_dropped_;
}

}  // namespace we::runtime
