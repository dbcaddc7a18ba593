#include "robot/runtime/robot_handle.hpp"

#include <cmath>
#include <sstream>
#include <type_traits>

#include "robot/common/checks.hpp"
#include "robot/runtime/robot_shared.hpp"

namespace we::runtime {

RobotHandle::RobotHandle(std::shared_ptr<RobotShared> shared) : shared_(std::move(shared)) {}

CommandResult RobotHandle::post(const Command& command) const { return post(command, nullptr); }

CommandResult RobotHandle::post(const Command& command, OutcomeFn done) const {
  std::lock_guard lock(shared_->mutex);
  if (!shared_->post_to_loop) return {false, "robot is not running"};
  if (const auto* t = std::get_if<Teleop>(&command)) {
    const auto& tw = t->twist;
    if (!std::isfinite(tw.vx) || !std::isfinite(tw.wz))
      return {false, "teleop: vx and wz must be finite numbers"};
    if (std::abs(tw.vx) > shared_->max_teleop_speed_mps) {
      std::ostringstream m;
      m << "teleop: |vx| must be at most " << shared_->max_teleop_speed_mps << " m/s (got " << tw.vx
        << ")";
      return {false, m.str()};
    }
    if (std::abs(tw.wz) > shared_->max_teleop_yaw_rate_rps) {
      std::ostringstream m;
      m << "teleop: |wz| must be at most " << shared_->max_teleop_yaw_rate_rps << " rad/s (got "
        << tw.wz << ")";
      return {false, m.str()};
    }
  }
  if (const auto* n = std::get_if<NavigateTo>(&command)) {
    if (!n->ring.empty()) {
      if (!shared_->rings.contains(n->ring))
        return {false, "navigate: no ring named '" + n->ring + "'"};
    } else if (!n->pose || !std::isfinite(n->pose->x) || !std::isfinite(n->pose->y) ||
               !std::isfinite(n->pose->yaw)) {
      return {false, "navigate: give a ring or a goal pose of finite numbers"};
    }
  }
  if (const auto* m = std::get_if<StartMission>(&command)) {
    if (auto errors = m->spec.validate(); !errors.empty())
      return {false, common::join_errors("mission", errors)};
    for (const auto& ring : m->spec.rings)
      if (!shared_->rings.contains(ring)) return {false, "mission: no ring named '" + ring + "'"};
  }
  if (const auto* t = std::get_if<TeachRing>(&command)) {
    if (t->name.empty() || t->name.size() > 64)
      return {false, "teach: the ring needs a name of 1 to 64 characters"};
    if (!(t->collar_height_m >= 0.0 && t->collar_height_m <= 0.5) ||
        !(t->inner_diameter_m > 0.0 && t->inner_diameter_m <= 1.0)) {
      std::ostringstream m;
      m << "teach: the collar height must be within [0, 0.5] m and the inner diameter within (0, "
           "1] m (got "
        << t->collar_height_m << " m and " << t->inner_diameter_m << " m)";
      return {false, m.str()};
    }
  }
  if (const auto* e = std::get_if<EditSite>(&command)) {
    // Cheap shape checks; the loop validates the edited site as a whole.
    if (e->ring.name.empty() || e->ring.name.size() > 64) {
      if (e->action != EditSite::Action::kReplaceZones)
        return {false, "site edit: the ring needs a name of 1 to 64 characters"};
    }
    if (e->zones.size() > EditSite::kMaxZones)
      return {false, "site edit: at most " + std::to_string(EditSite::kMaxZones) + " no-go zones"};
    for (const auto& z : e->zones) {
      if (z.polygon.size() > EditSite::kMaxZoneVertices)
        return {false, "site edit: zone '" + z.name + "' has more than " +
                           std::to_string(EditSite::kMaxZoneVertices) + " vertices"};
    }
  }
  if (const auto* n = std::get_if<Note>(&command)) {
    if (n->kind.empty() || n->message.empty() || n->message.size() > 1024)
      return {false, "note: give a kind and a message of 1 to 1024 characters"};
  }
  if (const auto* o = std::get_if<AddObstacle>(&command)) {
    if (!std::isfinite(o->p_map.x()) || !std::isfinite(o->p_map.y()) ||
        !(o->radius_m > 0.0 && o->radius_m <= 5.0)) {
      std::ostringstream m;
      m << "obstacle: the position must be finite and the radius within (0, 5] m (got "
        << o->radius_m << ")";
      return {false, m.str()};
    }
  }
  const std::uint64_t id = shared_->next_command_id++;
  if (done) shared_->pending_outcomes.emplace(id, std::move(done));
  shared_->post_to_loop(id, command);
  return {true, "queued", id};
}

std::shared_ptr<const site::Site> RobotHandle::site() const {
  std::lock_guard lock(shared_->mutex);
  return shared_->site;
}

bool RobotHandle::has_ring(const std::string& name) const {
  std::lock_guard lock(shared_->mutex);
  return shared_->rings.contains(name);
}

RobotHandle::Preview RobotHandle::preview_plan(
    const std::string& ring, const std::optional<geometry::Pose2>& goal,
    std::function<void(navigation::PlanOutcome)> done) const {
  std::lock_guard lock(shared_->mutex);
  if (shared_->planning == nullptr) return {PreviewStatus::kNotRunning, "robot is not running"};
  navigation::PlanJob job;
  const auto& t = shared_->latest;
  job.start = {t.p_map_base.x(), t.p_map_base.y(), t.rpy_map_base.yaw};
  job.map = shared_->costmap;
  if (!ring.empty()) {
    const auto it = shared_->rings.find(ring);
    if (it == shared_->rings.end())
      return {PreviewStatus::kUnknownRing, "no ring named '" + ring + "'"};
    job.ring_map = it->second;
  } else if (goal) {
    job.goal = *goal;
  } else {
    return {PreviewStatus::kNoGoal, "give a ring or a goal"};
  }
  const auto id = shared_->planning->submit(
      std::move(job), navigation::PlanningService::Priority::kPreview, std::move(done));
  if (id == 0) return {PreviewStatus::kBusy, "the planner is busy with another plan"};
  return {};
}

std::pair<std::shared_ptr<const planning::Path>, std::uint64_t> RobotHandle::navigation_path()
    const {
  std::lock_guard lock(shared_->mutex);
  return {shared_->navigation_path, shared_->navigation_path_seq};
}

Telemetry RobotHandle::telemetry() const {
  std::lock_guard lock(shared_->mutex);
  return shared_->latest;
}

std::vector<time::TaskStats> RobotHandle::loop_stats() const {
  std::lock_guard lock(shared_->mutex);
  if (shared_->executor == nullptr) return {};
  return shared_->executor->stats();
}

std::shared_ptr<const mapping::Costmap> RobotHandle::costmap() const {
  std::lock_guard lock(shared_->mutex);
  return shared_->costmap;
}

std::uint64_t RobotHandle::subscribe_telemetry(TelemetryFn fn) const {
  std::lock_guard lock(shared_->mutex);
  const auto id = shared_->next_id++;
  shared_->telemetry_subs.emplace(id, std::move(fn));
  return id;
}

std::uint64_t RobotHandle::subscribe_events(EventFn fn) const {
  std::lock_guard lock(shared_->mutex);
  const auto id = shared_->next_id++;
  shared_->event_subs.emplace(id, std::move(fn));
  return id;
}

std::uint64_t RobotHandle::subscribe_outcomes(OutcomeFn fn) const {
  std::lock_guard lock(shared_->mutex);
  const auto id = shared_->next_id++;
  shared_->outcome_subs.emplace(id, std::move(fn));
  return id;
}

void RobotHandle::unsubscribe(std::uint64_t id) const {
  std::lock_guard lock(shared_->mutex);
  shared_->telemetry_subs.erase(id);
  shared_->event_subs.erase(id);
  shared_->outcome_subs.erase(id);
}

}  // namespace we::runtime
