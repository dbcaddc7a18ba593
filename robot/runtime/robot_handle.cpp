#include "robot/runtime/robot_handle.hpp"

#include <cmath>
#include <sstream>
#include <type_traits>

#include "robot/runtime/robot_shared.hpp"

namespace we::runtime {

RobotHandle::RobotHandle(std::shared_ptr<RobotShared> shared) : shared_(std::move(shared)) {}

CommandResult RobotHandle::post(const Command& command) const {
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
  shared_->post_to_loop(command);
  return {true, "queued"};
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

void RobotHandle::unsubscribe(std::uint64_t id) const {
  std::lock_guard lock(shared_->mutex);
  shared_->telemetry_subs.erase(id);
  shared_->event_subs.erase(id);
}

}  // namespace we::runtime
