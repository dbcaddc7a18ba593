#include "robot/sim/route_runner.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "robot/common/checks.hpp"
#include "robot/geometry/angles.hpp"

namespace we::sim {

namespace {

using geometry::Vec2;
constexpr double kSpacingM = 0.05;

// Appends points every kSpacingM along the segment a -> b (b excluded).
void add_line(std::vector<Vec2>& out, const Vec2& a, const Vec2& b) {
  const double len = (b - a).norm();
  const int n = std::max(1, static_cast<int>(std::round(len / kSpacingM)));
  for (int i = 0; i < n; ++i) out.push_back(a + (b - a) * (static_cast<double>(i) / n));
}

// Appends an arc about `c` of radius r from angle a0 sweeping `sweep` [rad].
void add_arc(std::vector<Vec2>& out, const Vec2& c, double r, double a0, double sweep) {
  const int n = std::max(1, static_cast<int>(std::round(std::abs(sweep) * r / kSpacingM)));
  for (int i = 0; i < n; ++i) {
    const double a = a0 + sweep * static_cast<double>(i) / n;
    out.emplace_back(c.x() + r * std::cos(a), c.y() + r * std::sin(a));
  }
}

}  // namespace

std::vector<Vec2> scripted_route(std::string_view name, const geometry::Pose2& T_map_start) {
  std::vector<Vec2> local;  // in the start frame
  constexpr double kPi = std::numbers::pi;
  if (name == "loop7m") {
    const double r = 0.5;
    const double straight = (7.0 - 2.0 * kPi * r) / 2.0;
    add_line(local, {0.0, 0.0}, {straight, 0.0});
    add_arc(local, {straight, -r}, r, kPi / 2.0, -kPi);
    add_line(local, {straight, -2.0 * r}, {0.0, -2.0 * r});
    add_arc(local, {0.0, -r}, r, -kPi / 2.0, -kPi);
  } else if (name == "grid5m") {
    const Vec2 corners[] = {{0.5, 0.0}, {7.5, 0.0}, {7.5, 7.0}, {0.5, 7.0}};
    for (int i = 0; i < 4; ++i) add_line(local, corners[i], corners[(i + 1) % 4]);
  } else {
    return {};
  }
  const double c = std::cos(T_map_start.yaw), s = std::sin(T_map_start.yaw);
  std::vector<Vec2> out;
  out.reserve(local.size());
  for (const auto& p : local) {
    out.emplace_back(T_map_start.x + c * p.x() - s * p.y(), T_map_start.y + s * p.x() + c * p.y());
  }
  return out;
}

std::vector<std::string> ScriptedDriveParams::validate() const {
  std::vector<std::string> errors;
  common::require_positive(errors, "speed_mps", speed_mps);
  common::require_positive(errors, "lookahead_m", lookahead_m);
  common::require_positive(errors, "max_yaw_rate_rps", max_yaw_rate_rps);
  common::require_positive(errors, "rotate_in_place_rad", rotate_in_place_rad);
  common::require_positive(errors, "control_rate_hz", control_rate_hz);
  return errors;
}

ScriptedDriver::ScriptedDriver(const ScriptedDriveParams& params, std::vector<Vec2> closed_route)
    : params_(params), route_(std::move(closed_route)) {
  if (auto errors = params.validate(); !errors.empty())
    throw std::invalid_argument(common::join_errors("scripted drive", errors));
  if (route_.size() < 2) throw std::invalid_argument("scripted drive: route needs 2 waypoints");
}

kinematics::Twist2 ScriptedDriver::update(const geometry::Pose2& T_map_base) {
  const Vec2 p(T_map_base.x, T_map_base.y);
  const std::size_t n = route_.size();
  // Progress: the closest waypoint in the next 2 m of the route, so a loop
  // that passes near itself does not jump ahead.
  const auto window = std::min<std::size_t>(n - 1, static_cast<std::size_t>(2.0 / kSpacingM));
  std::size_t best = index_;
  double best_d = (route_[index_] - p).squaredNorm();
  for (std::size_t k = 1; k <= window; ++k) {
    const std::size_t i = (index_ + k) % n;
    const double d = (route_[i] - p).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  if (best < index_) ++laps_;
  index_ = best;
  std::size_t target = index_;
  double along = 0.0;
  while (along < params_.lookahead_m) {
    const std::size_t next = (target + 1) % n;
    along += (route_[next] - route_[target]).norm();
    target = next;
  }
  const Vec2 d = route_[target] - p;
  const double bearing = geometry::wrap_angle(std::atan2(d.y(), d.x()) - T_map_base.yaw);
  kinematics::Twist2 cmd;
  if (std::abs(bearing) > params_.rotate_in_place_rad) {
    cmd.wz = std::copysign(params_.max_yaw_rate_rps, bearing);
    return cmd;
  }
  // Pure pursuit: curvature 2 sin(alpha) / L to the lookahead point.
  const double curvature = 2.0 * std::sin(bearing) / std::max(d.norm(), 1e-3);
  cmd.vx = params_.speed_mps;
  cmd.wz = std::clamp(cmd.vx * curvature, -params_.max_yaw_rate_rps, params_.max_yaw_rate_rps);
  return cmd;
}

RouteRunStats run_route(Twin& twin, const kinematics::TrackedKinematics& kinematics,
                        const std::vector<Vec2>& closed_route, double duration_s,
                        const ScriptedDriveParams& drive, const RouteObserver& observer) {
  if (!(duration_s > 0.0))
    throw std::invalid_argument("run_route: duration must be > 0 s (got " +
                                std::to_string(duration_s) + ")");
  ScriptedDriver driver(drive, closed_route);
  RouteRunStats stats;
  const auto step = time::from_seconds(1.0 / twin.step_rate_hz());
  const auto control_period = time::from_seconds(1.0 / drive.control_rate_hz);
  const auto end = time::from_seconds(duration_s);
  time::Time next_control{0};
  for (time::Time now{0}; now <= end; now += step) {
    if (now >= next_control) {
      const auto rpm = kinematics.inverse(driver.update(twin.ground_truth().T_map_base));
      twin.drive().command_motor_rpm(rpm.left, rpm.right);
      next_control += control_period;
    }
    twin.step(now);
    ++stats.physics_steps;
    if (observer.on_step) observer.on_step(twin.ground_truth());
    if (auto enc = twin.drive().poll_encoders()) {
      ++stats.encoder_samples;
      if (observer.on_encoders) observer.on_encoders(*enc);
    }
    if (auto* imu = twin.imu()) {
      const auto samples = imu->poll();
      stats.imu_samples += samples.size();
      if (observer.on_imu && !samples.empty()) observer.on_imu(samples);
    }
    // The serial bytes as they come (a driver stamps them on arrival).
    if (auto* gnss = twin.gnss(); gnss != nullptr) {
      const auto bytes = gnss->read();
      stats.gnss_bytes += bytes.size();
      if (observer.on_gnss && !bytes.empty()) observer.on_gnss(bytes, now);
    }
    stats.sim_seconds = time::to_seconds(now);
  }
  stats.laps = driver.laps();
  return stats;
}

}  // namespace we::sim
