#include "robot/control/regulated_pure_pursuit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "robot/common/checks.hpp"
#include "robot/geometry/angles.hpp"

namespace we::control {

std::vector<std::string> RegulatedPurePursuitParams::validate() const {
  std::vector<std::string> e;
  auto pos = [&](const char* n, double v) { common::require_positive(e, n, v); };
  pos("desired_speed_mps", desired_speed_mps);
  pos("lookahead_time_s", lookahead_time_s);
  pos("min_lookahead_m", min_lookahead_m);
  if (!(max_lookahead_m >= min_lookahead_m))
    common::fail(e, "max_lookahead_m", "must be >= min_lookahead_m", max_lookahead_m);
  if (!(rotate_to_heading_angle_rad > 0.0 && rotate_to_heading_angle_rad < geometry::kPi))
    common::fail(e, "rotate_to_heading_angle_rad", "must be within (0, pi)",
                 rotate_to_heading_angle_rad);
  pos("rotate_to_heading_rate_rps", rotate_to_heading_rate_rps);
  if (!(rotate_exit_fraction > 0.0 && rotate_exit_fraction <= 1.0))
    common::fail(e, "rotate_exit_fraction", "must be within (0, 1]", rotate_exit_fraction);
  pos("rotate_gain", rotate_gain);
  pos("max_yaw_rate_rps", max_yaw_rate_rps);
  pos("max_linear_accel_mps2", max_linear_accel_mps2);
  pos("max_angular_accel_rps2", max_angular_accel_rps2);
  pos("regulated_min_radius_m", regulated_min_radius_m);
  common::require_non_negative(e, "regulated_min_speed_mps", regulated_min_speed_mps);
  if (!(regulated_min_speed_mps <= desired_speed_mps))
    common::fail(e, "regulated_min_speed_mps", "must be <= desired_speed_mps",
                 regulated_min_speed_mps);
  pos("cost_scaling_dist_m", cost_scaling_dist_m);
  pos("cost_scaling_gain", cost_scaling_gain);
  pos("approach_scaling_dist_m", approach_scaling_dist_m);
  pos("min_approach_speed_mps", min_approach_speed_mps);
  pos("goal_tolerance_m", goal_tolerance_m);
  pos("goal_yaw_tolerance_rad", goal_yaw_tolerance_rad);
  pos("cusp_tolerance_m", cusp_tolerance_m);
  common::require_non_negative(e, "collision_lookahead_s", collision_lookahead_s);
  return e;
}

const char* to_string(RppState s) {
  switch (s) {
    case RppState::kIdle:
      return "idle";
    case RppState::kFollowing:
      return "following";
    case RppState::kRotatingToPath:
      return "rotating_to_path";
    case RppState::kRotatingToGoal:
      return "rotating_to_goal";
    case RppState::kReached:
      return "reached";
    case RppState::kBlocked:
      return "blocked";
  }
  return "unknown";
}

RegulatedPurePursuit::RegulatedPurePursuit(const RegulatedPurePursuitParams& params)
    : params_(common::validated(params, "regulated pure pursuit")) {}

void RegulatedPurePursuit::set_path(planning::Path path) {
  path_ = std::move(path);
  s_.assign(path_.size(), 0.0);
  for (std::size_t i = 1; i < path_.size(); ++i)
    s_[i] = s_[i - 1] + std::hypot(path_[i].x - path_[i - 1].x, path_[i].y - path_[i - 1].y);
  // Segments of one direction; the pose where the direction changes (the
  // cusp) ends one and begins the next. path[i].reverse says how pose i is
  // reached, so the piece (i-1, i) is driven as pose i says.
  segments_.clear();
  std::size_t begin = 0;
  for (std::size_t i = 1; i < path_.size(); ++i) {
    const bool last = i + 1 == path_.size();
    if (last || path_[i + 1].reverse != path_[i].reverse) {
      segments_.push_back({begin, i, path_[i].reverse});
      begin = i;
    }
  }
  if (segments_.empty() && !path_.empty()) segments_.push_back({0, 0, path_.front().reverse});
  segment_ = 0;
  progress_ = segments_.empty() ? 0 : segments_.front().begin;
  rotating_to_path_ = rotating_to_goal_ = reached_ = false;
}

void RegulatedPurePursuit::clear() {
  set_path({});
  v_prev_ = w_prev_ = 0.0;
}

double RegulatedPurePursuit::remaining_length(std::size_t index, double t) const {
  if (path_.empty()) return 0.0;
  const std::size_t next = std::min(index + 1, path_.size() - 1);
  const double here = s_[index] + t * (s_[next] - s_[index]);
  return std::max(0.0, s_.back() - here);
}

RppOutput RegulatedPurePursuit::stop(RppOutput out, RppState state) {
  out.cmd = {};
  out.state = state;
  v_prev_ = w_prev_ = 0.0;
  return out;
}

// The footprint swept by the arc (v, w) from `pose` over `duration_s`,
// sampled finely enough for the checker's motion test.
bool RegulatedPurePursuit::arc_collides(const geometry::Pose2& pose, double v, double w,
                                        double duration_s) const {
  if (checker_ == nullptr || duration_s <= 0.0) return false;
  // Exact arc poses at most half a cell and 5 deg apart; the checker
  // covers the body between them.
  const double res = checker_->map().resolution();
  const double steps = std::max(std::abs(v) * duration_s / (0.5 * res),
                                std::abs(w) * duration_s / (5.0 * geometry::kPi / 180.0));
  const int n = std::clamp(static_cast<int>(std::ceil(steps)), 1, 400);
  std::vector<geometry::Pose2> poses;
  poses.reserve(static_cast<std::size_t>(n) + 1);
  poses.push_back(pose);
  for (int k = 1; k <= n; ++k)
    poses.push_back(kinematics::integrate(pose, {v, w}, duration_s * k / n));
  return checker_->motion_collides(poses, /*first_known_free=*/false);
}

RppOutput RegulatedPurePursuit::compute(const geometry::Pose2& T_map_base, double dt) {
  RppOutput out;
  if (segments_.empty()) return stop(out, RppState::kIdle);
  if (reached_) return stop(out, RppState::kReached);
  const auto& P = params_;
  const geometry::Vec2 robot(T_map_base.x, T_map_base.y);
  auto point = [&](std::size_t i) { return geometry::Vec2(path_[i].x, path_[i].y); };

  // Closest point, searched forward from the progress so far within this
  // segment (never backwards: a loop in the path cannot pull it back).
  Segment seg = segments_[segment_];
  double best = std::numeric_limits<double>::infinity();
  double best_t = 0.0;
  std::size_t best_i = progress_;
  const double search_until = s_[progress_] + P.max_lookahead_m + 1.0;
  for (std::size_t i = progress_; i < seg.end && s_[i] <= search_until; ++i) {
    const geometry::Vec2 a = point(i), b = point(i + 1);
    const geometry::Vec2 ab = b - a;
    const double len2 = ab.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((robot - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    const double d = (a + t * ab - robot).norm();
    if (d < best) {
      best = d;
      best_t = t;
      best_i = i;
    }
  }
  if (seg.end == seg.begin) best = (point(seg.end) - robot).norm();
  progress_ = best_i;
  out.tracking_error_m = best;
  out.distance_left_m = remaining_length(best_i, best_t);
  out.reverse = seg.reverse;

  const geometry::Vec2 seg_end = point(seg.end);
  const bool last_segment = segment_ + 1 == segments_.size();
  const double to_end = (seg_end - robot).norm();
  // The direction the segment is driven at its end (the heading, or its
  // opposite when reversing), and where the robot is relative to the end
  // along and across it: the end is reached within the tolerance or once
  // the robot has crossed the line through it at right angles, so that a
  // robot a few centimetres to the side does not turn round for it.
  // (The direction of the last piece that moves: a path may end with a turn
  // on the spot, a last pose on the same point with the goal heading.)
  geometry::Vec2 end_dir(std::cos(path_[seg.end].yaw), std::sin(path_[seg.end].yaw));
  if (seg.reverse) end_dir = -end_dir;
  for (std::size_t k = seg.end; k > seg.begin; --k) {
    const geometry::Vec2 d = point(k) - point(k - 1);
    if (d.norm() > 1e-6) {
      end_dir = d.normalized();
      break;
    }
  }
  const double along_end = (robot - seg_end).dot(end_dir);
  const double across_end =
      std::abs(end_dir.x() * (robot - seg_end).y() - end_dir.y() * (robot - seg_end).x());
  const double tolerance = last_segment ? P.goal_tolerance_m : P.cusp_tolerance_m;
  const bool at_end = to_end <= tolerance || (along_end >= 0.0 && across_end <= 2.0 * tolerance &&
                                              to_end <= 4.0 * tolerance);
  // The segment's end: a cusp (stop, take the next segment the other way)
  // or the goal (pivot to its heading).
  if (!last_segment && at_end) {
    ++segment_;
    progress_ = segments_[segment_].begin;
    rotating_to_path_ = false;
    return compute(T_map_base, dt);
  }
  if (last_segment && (rotating_to_goal_ || at_end)) {
    // Latched: drifting a few millimetres while pivoting must not restart
    // the approach (Nav2 #4937's oscillation between the two behaviours).
    rotating_to_goal_ = true;
    const double err = geometry::angle_diff(path_.back().yaw, T_map_base.yaw);
    out.carrot = seg_end;
    if (std::abs(err) <= P.goal_yaw_tolerance_rad) {
      reached_ = true;
      return stop(out, RppState::kReached);
    }
    double w = std::clamp(P.rotate_gain * err, -P.rotate_to_heading_rate_rps,
                          P.rotate_to_heading_rate_rps);
    // No overshoot: at most the rate that can still stop at the target.
    const double stop_rate = std::sqrt(2.0 * P.max_angular_accel_rps2 * std::abs(err));
    w = std::clamp(w, -stop_rate, stop_rate);
    w = std::clamp(w, w_prev_ - P.max_angular_accel_rps2 * dt,
                   w_prev_ + P.max_angular_accel_rps2 * dt);
    if (arc_collides(T_map_base, 0.0, w, std::abs(err / (w == 0.0 ? 1.0 : w))))
      return stop(out, RppState::kBlocked);
    out.cmd = {0.0, w};
    out.state = RppState::kRotatingToGoal;
    v_prev_ = 0.0;
    w_prev_ = w;
    return out;
  }

  // The carrot: where a circle of the lookahead radius about the robot
  // leaves the path ahead of the closest point, interpolated on the piece
  // it crosses (Nav2's circle-segment intersection), else the segment end.
  const double lookahead =
      std::clamp(std::abs(v_prev_) * P.lookahead_time_s, P.min_lookahead_m, P.max_lookahead_m);
  out.lookahead_m = lookahead;
  // Past the end the carrot runs on along the end's direction (Nav2's
  // interpolation after the goal), so the robot arrives on the final
  // heading instead of chasing a point that is beside or behind it.
  geometry::Vec2 carrot = seg_end + std::max(0.0, lookahead - to_end) * end_dir;
  for (std::size_t i = best_i; i < seg.end; ++i) {
    const geometry::Vec2 a = i == best_i ? point(i) + best_t * (point(i + 1) - point(i)) : point(i);
    const geometry::Vec2 b = point(i + 1);
    if ((b - robot).norm() < lookahead) continue;
    // |a + t (b - a) - robot| = L with a inside the circle: the root in (0, 1].
    const geometry::Vec2 d = b - a;
    const geometry::Vec2 f = a - robot;
    const double qa = d.squaredNorm();
    const double qb = 2.0 * f.dot(d);
    const double qc = f.squaredNorm() - lookahead * lookahead;
    const double disc = std::max(0.0, qb * qb - 4.0 * qa * qc);
    const double t = qa > 0.0 ? std::clamp((-qb + std::sqrt(disc)) / (2.0 * qa), 0.0, 1.0) : 1.0;
    carrot = a + t * d;
    break;
  }
  out.carrot = carrot;

  // The carrot in base_link; reversing, the rear is the front.
  const double c = std::cos(T_map_base.yaw), s = std::sin(T_map_base.yaw);
  const geometry::Vec2 rel = carrot - robot;
  const double cx = c * rel.x() + s * rel.y();
  const double cy = -s * rel.x() + c * rel.y();
  const double bearing = seg.reverse ? std::atan2(-cy, -cx) : std::atan2(cy, cx);
  const double enter = P.rotate_to_heading_angle_rad;
  if (std::abs(bearing) >= enter ||
      (rotating_to_path_ && std::abs(bearing) > enter * P.rotate_exit_fraction)) {
    // Pivot on the spot towards the carrot.
    rotating_to_path_ = true;
    double w = std::copysign(P.rotate_to_heading_rate_rps, bearing);
    const double stop_rate = std::sqrt(2.0 * P.max_angular_accel_rps2 * std::abs(bearing));
    w = std::clamp(w, -stop_rate, stop_rate);
    w = std::clamp(w, w_prev_ - P.max_angular_accel_rps2 * dt,
                   w_prev_ + P.max_angular_accel_rps2 * dt);
    // Brake any forward motion first.
    const double v = std::abs(v_prev_) <= P.max_linear_accel_mps2 * dt
                         ? 0.0
                         : v_prev_ - std::copysign(P.max_linear_accel_mps2 * dt, v_prev_);
    if (arc_collides(T_map_base, v, w, std::min(P.collision_lookahead_s, std::abs(bearing / w))))
      return stop(out, RppState::kBlocked);
    out.cmd = {v, w};
    out.state = RppState::kRotatingToPath;
    v_prev_ = v;
    w_prev_ = w;
    return out;
  }
  rotating_to_path_ = false;

  // Pure pursuit: the arc through the carrot, kappa = 2 y / d^2.
  const double d2 = std::max(1e-9, cx * cx + cy * cy);
  const double kappa = 2.0 * cy / d2;
  double v = P.desired_speed_mps;
  if (P.use_curvature_regulation && std::abs(kappa) > 1e-9) {
    const double radius = 1.0 / std::abs(kappa);
    if (radius < P.regulated_min_radius_m) v *= radius / P.regulated_min_radius_m;
  }
  if (P.use_cost_regulation && checker_ != nullptr) {
    const double clearance = checker_->clearance(T_map_base.x, T_map_base.y, T_map_base.yaw);
    if (clearance < P.cost_scaling_dist_m)
      v = std::min(v,
                   P.desired_speed_mps * P.cost_scaling_gain * clearance / P.cost_scaling_dist_m);
  }
  v = std::max(v, P.regulated_min_speed_mps);
  // Approach: slow down over the last metres of the segment (a cusp or the goal).
  const double seg_left = std::max(
      0.0, s_[seg.end] - (s_[best_i] + best_t * (s_[std::min(best_i + 1, seg.end)] - s_[best_i])));
  if (seg_left < P.approach_scaling_dist_m) {
    const double scaled = P.desired_speed_mps * to_end / P.approach_scaling_dist_m;
    v = std::min(v, std::max(scaled, P.min_approach_speed_mps));
  }
  if (seg.reverse) v = -v;
  // Acceleration, then the yaw-rate limit (which slows the linear speed so
  // that the curvature holds).
  v = std::clamp(v, v_prev_ - P.max_linear_accel_mps2 * dt, v_prev_ + P.max_linear_accel_mps2 * dt);
  double w = v * kappa;
  if (std::abs(w) > P.max_yaw_rate_rps) {
    v *= P.max_yaw_rate_rps / std::abs(w);
    w = std::copysign(P.max_yaw_rate_rps, w);
  }
  // Collision look-ahead along the commanded arc, at most to the carrot.
  const double horizon =
      std::min(P.collision_lookahead_s, std::sqrt(d2) / std::max(std::abs(v), 1e-3));
  if (arc_collides(T_map_base, v, w, horizon)) return stop(out, RppState::kBlocked);
  out.cmd = {v, w};
  out.state = RppState::kFollowing;
  v_prev_ = v;
  w_prev_ = w;
  return out;
}

}  // namespace we::control
