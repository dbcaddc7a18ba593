#include "robot/navigation/navigator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "robot/common/checks.hpp"

namespace we::navigation {

namespace {
// Backing out is checked pose by pose at this spacing: a costmap cell [m].
constexpr double kBackoutStepM = 0.05;
}  // namespace

std::vector<std::string> NavigatorParams::validate() const {
  std::vector<std::string> e;
  common::add_prefixed(e, "rpp.", rpp.validate());
  common::add_prefixed(e, "aligner.", aligner.validate());
  if (max_replans < 0) common::fail(e, "max_replans", "must be >= 0", max_replans);
  common::require_positive(e, "replan_tracking_error_m", replan_tracking_error_m);
  common::require_positive(e, "blocked_replan_after_s", blocked_replan_after_s);
  common::require_positive(e, "timeout_s", timeout_s);
  common::require_positive(e, "ring_wait_s", ring_wait_s);
  if (ring_frames < 1) common::fail(e, "ring_frames", "must be >= 1", ring_frames);
  common::require_non_negative(e, "retarget_until_m", retarget_until_m);
  common::require_positive(e, "ring_max_offset_m", ring_max_offset_m);
  common::require_non_negative(e, "backout_max_m", backout_max_m);
  common::require_positive(e, "backout_speed_mps", backout_speed_mps);
  common::require_non_negative(e, "after_closure_backout_m", after_closure_backout_m);
  return e;
}

const char* to_string(NavPhase p) {
  switch (p) {
    case NavPhase::kIdle:
      return "idle";
    case NavPhase::kBackingOut:
      return "backing_out";
    case NavPhase::kPlanning:
      return "planning";
    case NavPhase::kFollowing:
      return "following";
    case NavPhase::kTargeting:
      return "targeting";
    case NavPhase::kAligning:
      return "aligning";
  }
  return "unknown";
}

const char* to_string(NavOutcome o) {
  switch (o) {
    case NavOutcome::kNone:
      return "none";
    case NavOutcome::kReached:
      return "reached";
    case NavOutcome::kBlocked:
      return "blocked";
    case NavOutcome::kNoPath:
      return "no_path";
    case NavOutcome::kTimeout:
      return "timeout";
    case NavOutcome::kCancelled:
      return "cancelled";
    case NavOutcome::kEStopped:
      return "e_stopped";
  }
  return "unknown";
}

const char* to_string(Targeting t) {
  switch (t) {
    case Targeting::kNone:
      return "none";
    case Targeting::kRegistered:
      return "registered";
    case Targeting::kCentroid:
      return "centroid_fallback";
    case Targeting::kTaught:
      return "taught_position";
  }
  return "unknown";
}

Navigator::Navigator(const NavigatorParams& params, PlanningService& planner, EventFn on_event)
    : params_(common::validated(params, "navigator")),
      planner_(planner),
      on_event_(std::move(on_event)),
      rpp_(params.rpp),
      aligner_(params.aligner) {}

Navigator::~Navigator() {
  if (pending_plan_ != 0) planner_.cancel(pending_plan_);
}

const mapping::FootprintChecker& Navigator::checker_for(
    const std::shared_ptr<const mapping::Costmap>& map) {
  if (!checker_ || checker_map_ != map) {
    checker_ = std::make_unique<mapping::FootprintChecker>(*map, 72);
    strict_checker_ =
        std::make_unique<mapping::FootprintChecker>(*map, 72, -0.5 * map->resolution());
    checker_map_ = map;  // keeps the snapshot alive as long as its checker
  }
  return *checker_;
}

void Navigator::start(const NavGoal& goal, const NavInputs& in) {
  if (active()) finish(NavOutcome::kCancelled, in.now_s, "replaced by a new goal");
  status_ = NavStatus{};
  status_.goal = goal;
  status_.started_s = in.now_s;
  status_.path_seq = ++path_counter_;  // the cleared path, published as such
  path_.reset();
  rpp_.clear();
  aligner_.stop();
  seen_.clear();
  blocked_since_s_ = -1.0;
  last_update_s_ = in.now_s;
  double backout = in.costmap ? backout_distance(in.T_map_base, in.costmap) : 0.0;
  if (goal.back_out_first_m > backout && in.costmap) {
    // Only as far as the way back is clear (strictly) on the map.
    const double c = std::cos(in.T_map_base.yaw), s = std::sin(in.T_map_base.yaw);
    double d = 0.0;
    while (d + kBackoutStepM <= goal.back_out_first_m + 1e-9 &&
           !strict_checker_->collides(in.T_map_base.x - (d + kBackoutStepM) * c,
                                      in.T_map_base.y - (d + kBackoutStepM) * s, in.T_map_base.yaw))
      d += kBackoutStepM;
    backout = std::max(backout, d);
  }
  if (backout > 0.0) {
    status_.phase = NavPhase::kBackingOut;
    backout_m_ = backout;
    backout_from_odom_ = in.T_odom_base.translation().head<2>();
    if (on_event_) {
      char text[160];
      std::snprintf(text, sizeof text, "navigation: %s; backing out %.2f m first",
                    goal.back_out_first_m > 0.0
                        ? "the chamber was over a collar"
                        : "the footprint touches an obstacle where it stands",
                    backout);
      on_event_(false, text);
    }
    return;
  }
  request_plan(in, "");
}

double Navigator::backout_distance(const geometry::Pose2& start,
                                   const std::shared_ptr<const mapping::Costmap>& map) {
  const auto& padded = checker_for(map);
  if (!padded.collides(start.x, start.y, start.yaw)) return 0.0;
  // Back the way it came: out of what it stands in (those poses collide,
  // as the start does), then clear strictly on every pose (it may graze
  // the padding, never enter another obstacle) until the padding is clear
  // too, so the plan from there starts clear.
  const double c = std::cos(start.yaw), s = std::sin(start.yaw);
  bool left = !strict_checker_->collides(start.x, start.y, start.yaw);
  for (double d = kBackoutStepM; d <= params_.backout_max_m + 1e-9; d += kBackoutStepM) {
    const double x = start.x - d * c, y = start.y - d * s;
    if (!strict_checker_->collides(x, y, start.yaw)) {
      left = true;
    } else if (left) {
      return -1.0;  // into another obstacle
    }
    if (left && !padded.collides(x, y, start.yaw)) return d;
  }
  return -1.0;
}

// Straight back on the odometry (continuous, no GNSS jumps) until the
// distance is covered; then the plan starts from a free pose.
kinematics::Twist2 Navigator::back_out(const NavInputs& in) {
  const double moved = (in.T_odom_base.translation().head<2>() - backout_from_odom_).norm();
  if (moved >= backout_m_) {
    request_plan(in, "");
    return {};
  }
  return {-params_.backout_speed_mps, 0.0};
}

void Navigator::request_plan(const NavInputs& in, const std::string& why) {
  if (pending_plan_ != 0) planner_.cancel(pending_plan_);
  status_.phase = NavPhase::kPlanning;
  PlanJob job;
  job.start = in.T_map_base;
  job.map = in.costmap;
  if (!status_.goal.ring.empty()) {
    job.ring_map = status_.goal.p_map_ring;
  } else {
    job.goal = status_.goal.pose;
  }
  {
    std::lock_guard lock(mailbox_->mutex);
    mailbox_->outcome.reset();
  }
  // The worker delivers to the mailbox (any thread); update() collects it.
  std::weak_ptr<Mailbox> box = mailbox_;
  pending_plan_ = planner_.submit(std::move(job), PlanningService::Priority::kNavigation,
                                  [box](PlanOutcome out) {
                                    if (auto b = box.lock()) {
                                      std::lock_guard lock(b->mutex);
                                      b->outcome = std::move(out);
                                    }
                                  });
  if (!why.empty() && on_event_) on_event_(true, "navigation: replanning (" + why + ")");
}

void Navigator::cancel(NavOutcome why, double now_s, const std::string& message) {
  if (!active()) return;
  finish(why, now_s, message);
}

void Navigator::finish(NavOutcome outcome, double now_s, const std::string& message) {
  if (pending_plan_ != 0) {
    planner_.cancel(pending_plan_);
    pending_plan_ = 0;
  }
  status_.phase = NavPhase::kIdle;
  status_.outcome = outcome;
  status_.message = message;
  status_.distance_left_m = 0.0;
  status_.eta_s = 0.0;
  rpp_.clear();
  aligner_.stop();
  const std::string what =
      status_.goal.ring.empty() ? "the goal pose" : "ring " + status_.goal.ring;
  char text[320];
  std::snprintf(text, sizeof text, "navigation to %s: %s after %.1f s%s%s", what.c_str(),
                to_string(outcome), now_s - status_.started_s, message.empty() ? "" : ": ",
                message.c_str());
  if (on_event_) on_event_(outcome != NavOutcome::kReached, text);
}

void Navigator::on_plan(PlanOutcome out, const NavInputs& in) {
  pending_plan_ = 0;
  status_.plan_ms = out.total_ms;
  if (!out.ok()) {
    if (out.status == planning::PlanStatus::kCancelled) return;
    // A plan that failed from where the robot stands: no motion, no retry.
    finish(NavOutcome::kNoPath, in.now_s,
           std::string(planning::to_string(out.status)) + ": " + out.message);
    return;
  }
  status_.has_staging = true;
  status_.path_length_m = out.metrics.length_m;
  status_.staging = out.goal;
  path_ = std::make_shared<const planning::Path>(std::move(out.path));
  path_map_ = out.map;
  status_.path_seq = ++path_counter_;
  rpp_.set_path(*path_);
  status_.phase = NavPhase::kFollowing;
  blocked_since_s_ = -1.0;
  if (on_event_) {
    char text[200];
    std::snprintf(text, sizeof text, "navigation: %.2f m to %s, planned in %.1f ms",
                  out.metrics.length_m,
                  status_.goal.ring.empty() ? "the goal"
                                            : ("the staging pose of " + status_.goal.ring).c_str(),
                  out.total_ms);
    on_event_(false, text);
  }
}

bool Navigator::remaining_path_collides() const {
  if (!path_ || !checker_) return false;
  std::vector<geometry::Pose2> poses;
  for (const auto& p : *path_) poses.push_back({p.x, p.y, p.yaw});
  return checker_->motion_collides(poses, false);
}

kinematics::Twist2 Navigator::update(const NavInputs& in) {
  dt_ = std::max(0.0, in.now_s - last_update_s_);
  last_update_s_ = in.now_s;
  if (!active()) return {};
  if (in.now_s - status_.started_s > params_.timeout_s) {
    finish(NavOutcome::kTimeout, in.now_s, "the navigation took longer than its timeout");
    return {};
  }
  for (const auto& s : in.sightings) {
    if (s.ring != status_.goal.ring || status_.goal.ring.empty()) continue;
    if ((s.p_odom - (in.T_odom_map *
                     geometry::Vec3(status_.goal.p_map_ring.x(), status_.goal.p_map_ring.y(), 0.0))
                        .head<2>())
            .norm() > params_.ring_max_offset_m)
      continue;
    if (status_.phase == NavPhase::kTargeting || status_.phase == NavPhase::kAligning)
      seen_.push_back(s);
  }
  switch (status_.phase) {
    case NavPhase::kIdle:
      return {};
    case NavPhase::kBackingOut:
      return back_out(in);
    case NavPhase::kPlanning: {
      std::optional<PlanOutcome> out;
      {
        std::lock_guard lock(mailbox_->mutex);
        if (mailbox_->outcome && mailbox_->outcome->id == pending_plan_) {
          out = std::move(mailbox_->outcome);
          mailbox_->outcome.reset();
        }
      }
      if (out) on_plan(std::move(*out), in);
      if (status_.phase == NavPhase::kFollowing) return follow(in);
      return {};
    }
    case NavPhase::kFollowing:
      return follow(in);
    case NavPhase::kTargeting:
      return target(in);
    case NavPhase::kAligning:
      return align(in);
  }
  return {};
}

kinematics::Twist2 Navigator::follow(const NavInputs& in) {
  const auto& checker = checker_for(in.costmap);
  // Stopped within the padding of an obstacle (a tracking error, a moved
  // estimate): the look-ahead holds the robot to the strict test until it
  // is clear again, so that it can drive out instead of standing blocked.
  const auto& p = in.T_map_base;
  const bool near_contact =
      checker.collides(p.x, p.y, p.yaw) && !strict_checker_->collides(p.x, p.y, p.yaw);
  rpp_.set_checker(near_contact ? strict_checker_.get() : &checker);
  // The costmap changed under the path (an obstacle was added): replan at
  // once if what is left of the path now collides.
  if (in.costmap != path_map_) {
    path_map_ = in.costmap;
    if (remaining_path_collides()) {
      if (status_.replans >= params_.max_replans) {
        finish(NavOutcome::kBlocked, in.now_s, "the path is blocked and the replans ran out");
        return {};
      }
      ++status_.replans;
      request_plan(in, "an obstacle on the path");
      return {};
    }
  }
  const auto out = rpp_.compute(in.T_map_base, dt_);
  status_.rpp = out.state;
  status_.distance_left_m = out.distance_left_m;
  status_.tracking_error_m = out.tracking_error_m;
  status_.eta_s = out.distance_left_m / params_.rpp.desired_speed_mps;
  switch (out.state) {
    case control::RppState::kReached:
      status_.staging_time_s = in.now_s - status_.started_s;
      if (!status_.goal.ring.empty() && status_.goal.align) {
        status_.phase = NavPhase::kTargeting;
        targeting_since_s_ = in.now_s;
        seen_.clear();
        if (on_event_) {
          char text[160];
          std::snprintf(text, sizeof text, "navigation: at the staging pose of %s after %.1f s",
                        status_.goal.ring.c_str(), status_.staging_time_s);
          on_event_(false, text);
        }
        return {};
      }
      finish(NavOutcome::kReached, in.now_s, "");
      return {};
    case control::RppState::kBlocked:
      if (blocked_since_s_ < 0.0) {
        blocked_since_s_ = in.now_s;
        // One event per episode, not one per stop of a stop-and-go.
        if (on_event_ && in.now_s - last_blocked_event_s_ > 5.0)
          on_event_(true, "navigation: blocked ahead, stopped");
        last_blocked_event_s_ = in.now_s;
      }
      if (in.now_s - blocked_since_s_ >= params_.blocked_replan_after_s) {
        if (status_.replans >= params_.max_replans) {
          finish(NavOutcome::kBlocked, in.now_s, "blocked and the replans ran out");
          return {};
        }
        ++status_.replans;
        request_plan(in, "blocked ahead");
      }
      return {};
    default:
      blocked_since_s_ = -1.0;
      if (out.tracking_error_m > params_.replan_tracking_error_m) {
        if (status_.replans >= params_.max_replans) {
          finish(NavOutcome::kBlocked, in.now_s, "off the path and the replans ran out");
          return {};
        }
        ++status_.replans;
        char why[80];
        std::snprintf(why, sizeof why, "%.2f m off the path", out.tracking_error_m);
        request_plan(in, why);
        return {};
      }
      return out.cmd;
  }
}

kinematics::Twist2 Navigator::target(const NavInputs& in) {
  int registered = 0;
  for (const auto& s : seen_) registered += s.registered;
  const bool waited = in.now_s - targeting_since_s_ >= params_.ring_wait_s;
  if (registered >= params_.ring_frames || waited) begin_alignment(in);
  return {};
}

void Navigator::begin_alignment(const NavInputs& in) {
  // The mean of the newest registered sightings; else of the centroid
  // fallbacks; else the taught (surveyed) position through odom <- map.
  std::vector<geometry::Vec2> use;
  for (auto it = seen_.rbegin();
       it != seen_.rend() && static_cast<int>(use.size()) < params_.ring_frames; ++it)
    if (it->registered) use.push_back(it->p_odom);
  Targeting how = Targeting::kRegistered;
  if (use.empty()) {
    for (auto it = seen_.rbegin();
         it != seen_.rend() && static_cast<int>(use.size()) < params_.ring_frames; ++it)
      use.push_back(it->p_odom);
    how = Targeting::kCentroid;
  }
  geometry::Vec2 target = geometry::Vec2::Zero();
  if (use.empty()) {
    const auto& p = status_.goal.p_map_ring;
    target = (in.T_odom_map * geometry::Vec3(p.x(), p.y(), 0.0)).head<2>();
    how = Targeting::kTaught;
  } else {
    for (const auto& p : use) target += p;
    target /= static_cast<double>(use.size());
  }
  status_.targeting = how;
  status_.target_frames = static_cast<int>(use.size());
  status_.target_odom = target;
  status_.target_set_s = in.now_s;
  aligner_.start(target, status_.goal.collar_height_m, in.now_s);
  status_.phase = NavPhase::kAligning;
  if (on_event_) {
    char text[200];
    std::snprintf(text, sizeof text,
                  "navigation: aligning the chamber over %s on its %s (%d frames)",
                  status_.goal.ring.c_str(), to_string(how), status_.target_frames);
    on_event_(how != Targeting::kRegistered, text);
  }
}

kinematics::Twist2 Navigator::align(const NavInputs& in) {
  // While the TCP is still well away, a fresh registered frame refines the
  // target (the camera sees the collar less as the chamber comes over it).
  if (status_.targeting == Targeting::kRegistered && !seen_.empty() && seen_.back().registered &&
      seen_.back().stamp_s > status_.target_set_s &&
      status_.tcp_error_m > params_.retarget_until_m) {
    std::vector<geometry::Vec2> use;
    for (auto it = seen_.rbegin();
         it != seen_.rend() && static_cast<int>(use.size()) < params_.ring_frames; ++it)
      if (it->registered) use.push_back(it->p_odom);
    geometry::Vec2 target = geometry::Vec2::Zero();
    for (const auto& p : use) target += p;
    target /= static_cast<double>(use.size());
    status_.target_odom = target;
    status_.target_set_s = in.now_s;
    aligner_.retarget(target);
  }
  const auto out = aligner_.update(in.T_odom_base, in.now_s);
  status_.align = out.state;
  status_.tcp_error_m = out.error_m;
  status_.distance_left_m = out.error_m;
  status_.eta_s = out.error_m / params_.aligner.max_speed_mps;
  if (out.state == control::AlignState::kAligned) {
    char text[120];
    std::snprintf(text, sizeof text, "TCP %.1f mm from the target (%s)", 1e3 * out.error_m,
                  to_string(status_.targeting));
    finish(NavOutcome::kReached, in.now_s, text);
    return {};
  }
  if (out.state == control::AlignState::kTimeout) {
    finish(NavOutcome::kTimeout, in.now_s, "the TCP alignment timed out");
    return {};
  }
  return out.cmd;
}

}  // namespace we::navigation
