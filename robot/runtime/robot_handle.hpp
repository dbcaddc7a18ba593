#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "robot/planning/path.hpp"
#include "robot/runtime/types.hpp"

namespace we::mapping {
class Costmap;
}
namespace we::navigation {
struct PlanOutcome;
}
namespace we::site {
struct Site;
}
#include "robot/time/periodic_executor.hpp"

namespace we::runtime {

struct RobotShared;

/// The thread-safe face of the Robot (DESIGN.md section 4). Copyable; every
/// call may come from any thread. Commands are validated here and applied on
/// the robot loop; telemetry and event callbacks run on the loop thread and
/// must return quickly (post the work elsewhere). A callback may still run
/// once shortly after unsubscribe() returns.
class RobotHandle {
 public:
  using TelemetryFn = std::function<void(const Telemetry&)>;
  using EventFn = std::function<void(const Event&)>;
  using OutcomeFn = std::function<void(const CommandOutcome&)>;

  explicit RobotHandle(std::shared_ptr<RobotShared> shared);

  /// Validates and queues; the result carries the command's id.
  CommandResult post(const Command& command) const;
  /// A tracked command: as post(), and when queued, `done` runs once on the
  /// loop thread with what the loop made of it, as do the outcome
  /// subscribers. `done` never runs if the robot stops first.
  CommandResult post(const Command& command, OutcomeFn done) const;
  Telemetry telemetry() const;
  std::vector<time::TaskStats> loop_stats() const;
  /// The site costmap (immutable snapshot; safe to read from any thread).
  std::shared_ptr<const mapping::Costmap> costmap() const;

  enum class PreviewStatus { kQueued, kBusy, kUnknownRing, kNoGoal, kNotRunning };
  struct Preview {
    PreviewStatus status = PreviewStatus::kQueued;
    std::string message;
  };
  /// A plan preview from the current estimate to a ring's staging pose
  /// (`ring`) or to `goal`, on the robot's planning worker: never on the
  /// caller's thread. `done` runs on the worker, only when queued, and must
  /// return quickly. A busy worker refuses it (previews wait for nothing).
  Preview preview_plan(const std::string& ring, const std::optional<geometry::Pose2>& goal,
                       std::function<void(navigation::PlanOutcome)> done) const;
  /// The path the navigator follows (null before the first) and its
  /// sequence number (telemetry's navigation.path_seq).
  std::pair<std::shared_ptr<const planning::Path>, std::uint64_t> navigation_path() const;

  /// The robot's site now (taught rings included): a snapshot, safe to keep.
  std::shared_ptr<const site::Site> site() const;
  /// Whether the site has a ring of that name (taught ones included).
  bool has_ring(const std::string& name) const;

  std::uint64_t subscribe_telemetry(TelemetryFn fn) const;
  std::uint64_t subscribe_events(EventFn fn) const;
  /// The outcomes of tracked commands (post with a callback), whoever posted them.
  std::uint64_t subscribe_outcomes(OutcomeFn fn) const;
  void unsubscribe(std::uint64_t id) const;

 private:
  std::shared_ptr<RobotShared> shared_;
};

}  // namespace we::runtime
