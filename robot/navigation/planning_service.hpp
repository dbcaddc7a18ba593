#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "robot/mapping/costmap.hpp"
#include "robot/planning/hybrid_a_star.hpp"
#include "robot/planning/smoother.hpp"
#include "robot/planning/staging.hpp"

namespace we::navigation {

struct PlanningServiceParams {
  planning::HybridAStarParams hybrid;
  planning::SmootherParams smoother;
  planning::StagingParams staging;
  /// A tracked base turns on the spot, Hybrid-A* (with its minimum turning
  /// radius) cannot: near its goal it makes up for it with three-point
  /// turns, reversing beside the collars. When the goal lies more than 45
  /// deg off the robot's heading, a second plan starts from the robot
  /// turned on the spot towards it (if that turn is free) and the cheaper
  /// is driven; the follower turns on the spot at the start of a path that
  /// begins on another heading.
  bool pivot_start = true;
  /// Also a straight line between two turns on the spot, for goals this
  /// close when its sweep is free: what a tracked base does best [m].
  double straight_max_m = 3.0;
  double pivot_cost_m_per_rad = 0.3;  ///< a turn on the spot, in metres of path [m/rad]
  double cusp_cost_m = 1.0;           ///< a change of direction, in metres of path [m]

  std::vector<std::string> validate() const;
};

/// What to plan: from `start` to `goal`, or to the staging pose of a ring
/// at `ring_map` (the approach heading nearest the bearing from the start).
struct PlanJob {
  geometry::Pose2 start;
  geometry::Pose2 goal;
  std::optional<geometry::Vec2> ring_map;
  std::shared_ptr<const mapping::Costmap> map;
};

struct PlanOutcome {
  std::uint64_t id = 0;
  planning::PlanStatus status = planning::PlanStatus::kNoPath;
  std::string message;
  geometry::Pose2 start;
  geometry::Pose2 goal;  ///< the goal planned to (the staging pose for a ring)
  planning::Path path;   ///< smoothed and resampled; empty unless found
  planning::PathMetrics metrics;
  /// What plans are compared by: length plus turns on the spot and
  /// direction changes priced in metres (pivot_cost_m_per_rad, cusp_cost_m) [m].
  double cost_m = 0.0;
  int iterations = 0;
  double search_ms = 0.0;                       ///< Hybrid-A* alone [ms]
  double total_ms = 0.0;                        ///< staging, search and smoothing [ms]
  std::shared_ptr<const mapping::Costmap> map;  ///< the snapshot it was planned on
  bool ok() const { return status == planning::PlanStatus::kFound; }
};

/// Plans off the robot loop (DESIGN.md section 4: never on the loop, never
/// on the server's io threads). One worker thread runs jobs in order:
/// navigation plans and costmap work queue; a preview (the API's plan
/// request) is refused while anything runs or waits, so it never delays the
/// robot. Planners are kept per costmap snapshot (their heuristic grids and
/// footprint tables cost more than a plan on a large site). Without a
/// worker (lockstep runs, tests) a job runs at once in the caller, so a
/// seeded run repeats exactly.
class PlanningService {
 public:
  enum class Priority { kNavigation, kPreview };
  using Done = std::function<void(PlanOutcome)>;

  /// Throws std::invalid_argument for invalid params.
  explicit PlanningService(const PlanningServiceParams& params);
  ~PlanningService();
  PlanningService(const PlanningService&) = delete;
  PlanningService& operator=(const PlanningService&) = delete;

  void start_worker();
  /// Cancels what runs, drops what waits (their callbacks are not called),
  /// joins. Idempotent.
  void stop_worker();

  /// Queues a plan; `done` runs on the worker (or in the caller without
  /// one) and must return quickly. Returns the job id, or 0 when refused (a
  /// preview while busy).
  std::uint64_t submit(PlanJob job, Priority priority, Done done);
  /// Other work for the worker (a costmap rebuild); runs in order.
  void post(std::function<void()> work);
  /// Plans at once on the calling thread. Only from inside post()ed work
  /// (which holds the worker's planner): a mission ordering its rings plans
  /// every leg in one work item.
  PlanOutcome plan_in_work(const PlanJob& job);
  /// Stops job `id` if it waits or runs; its callback gets kCancelled.
  void cancel(std::uint64_t id);
  bool busy() const;
  bool threaded() const { return worker_.joinable(); }
  const PlanningServiceParams& params() const { return params_; }

 private:
  struct Entry {
    std::uint64_t id = 0;  // 0: a work item
    PlanJob job;
    Done done;
    std::function<void()> work;
  };
  void worker_loop();
  /// Runs the entry; returns what delivers its outcome (its callback), for
  /// the caller to run once the worker no longer counts as busy.
  std::function<void()> execute(Entry& entry);
  PlanOutcome plan(std::uint64_t id, const PlanJob& job, const std::atomic<bool>& cancel);

  PlanningServiceParams params_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Entry> queue_;
  std::uint64_t next_id_ = 1;
  std::uint64_t running_id_ = 0;
  bool running_ = false;
  bool stopping_ = false;
  std::atomic<bool> cancel_running_{false};
  std::mutex execute_mutex_;  // one job at a time, also without a worker
  std::shared_ptr<const mapping::Costmap> planner_map_;
  std::unique_ptr<planning::HybridAStar> planner_;
  std::thread worker_;
};

}  // namespace we::navigation
