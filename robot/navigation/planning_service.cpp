#include "robot/navigation/planning_service.hpp"

#include <chrono>
#include <cmath>
#include <limits>

#include "robot/common/checks.hpp"
#include "robot/geometry/angles.hpp"

namespace we::navigation {

std::vector<std::string> PlanningServiceParams::validate() const {
  std::vector<std::string> e;
  common::add_prefixed(e, "hybrid_astar.", hybrid.validate());
  common::add_prefixed(e, "smoother.", smoother.validate());
  common::add_prefixed(e, "staging.", staging.validate());
  return e;
}

PlanningService::PlanningService(const PlanningServiceParams& params)
    : params_(common::validated(params, "planning service")) {}

PlanningService::~PlanningService() { stop_worker(); }

void PlanningService::start_worker() {
  if (worker_.joinable()) return;
  {
    std::lock_guard lock(mutex_);
    stopping_ = false;
  }
  worker_ = std::thread([this] { worker_loop(); });
}

void PlanningService::stop_worker() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
    queue_.clear();
  }
  cancel_running_ = true;
  wake_.notify_all();
  if (worker_.joinable()) worker_.join();
}

std::uint64_t PlanningService::submit(PlanJob job, Priority priority, Done done) {
  Entry entry;
  {
    std::lock_guard lock(mutex_);
    if (priority == Priority::kPreview && (running_ || !queue_.empty())) return 0;
    entry.id = next_id_++;
    entry.job = std::move(job);
    entry.done = std::move(done);
    if (worker_.joinable()) {
      const auto id = entry.id;
      queue_.push_back(std::move(entry));
      wake_.notify_one();
      return id;
    }
  }
  execute(entry)();
  return entry.id;
}

void PlanningService::post(std::function<void()> work) {
  Entry entry;
  entry.work = std::move(work);
  {
    std::lock_guard lock(mutex_);
    if (worker_.joinable()) {
      queue_.push_back(std::move(entry));
      wake_.notify_one();
      return;
    }
  }
  execute(entry)();
}

void PlanningService::cancel(std::uint64_t id) {
  std::optional<Entry> dropped;
  {
    std::lock_guard lock(mutex_);
    if (running_ && running_id_ == id) {
      cancel_running_ = true;
      return;
    }
    for (auto it = queue_.begin(); it != queue_.end(); ++it) {
      if (it->id == id) {
        dropped = std::move(*it);
        queue_.erase(it);
        break;
      }
    }
  }
  if (dropped && dropped->done) {
    PlanOutcome out;
    out.id = id;
    out.status = planning::PlanStatus::kCancelled;
    out.message = "cancelled before it started";
    dropped->done(std::move(out));
  }
}

PlanOutcome PlanningService::plan_in_work(const PlanJob& job) {
  static const std::atomic<bool> kNever{false};
  return plan(0, job, kNever);
}

bool PlanningService::busy() const {
  std::lock_guard lock(mutex_);
  return running_ || !queue_.empty();
}

void PlanningService::worker_loop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
    if (stopping_) return;
    Entry entry = std::move(queue_.front());
    queue_.pop_front();
    running_ = true;
    running_id_ = entry.id;
    cancel_running_ = false;
    lock.unlock();
    auto deliver = execute(entry);
    lock.lock();
    running_ = false;
    running_id_ = 0;
    // The callback runs once the worker is idle: whoever it answers may
    // ask for the next preview at once and is not refused as "busy".
    lock.unlock();
    deliver();
    lock.lock();
  }
}

std::function<void()> PlanningService::execute(Entry& entry) {
  std::lock_guard exec(execute_mutex_);
  if (entry.work) {
    entry.work();
    return [] {};
  }
  auto out = std::make_shared<PlanOutcome>(plan(entry.id, entry.job, cancel_running_));
  return [done = std::move(entry.done), out] {
    if (done) done(std::move(*out));
  };
}

PlanOutcome PlanningService::plan(std::uint64_t id, const PlanJob& job,
                                  const std::atomic<bool>& cancel) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanOutcome out;
  out.id = id;
  out.start = job.start;
  out.goal = job.goal;
  out.map = job.map;
  auto elapsed_ms = [&] {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  };
  if (!job.map) {
    out.message = "no costmap";
    return out;
  }
  if (planner_map_ != job.map) {
    planner_ = std::make_unique<planning::HybridAStar>(*job.map, params_.hybrid);
    planner_map_ = job.map;  // keeps the snapshot alive as long as its planner
  }
  if (job.ring_map) {
    const double bearing =
        std::atan2(job.ring_map->y() - job.start.y, job.ring_map->x() - job.start.x);
    const auto staging =
        planning::staging_pose(*job.ring_map, planner_->checker(), params_.staging, bearing);
    if (!staging) {
      out.status = planning::PlanStatus::kGoalInCollision;
      out.message = "no collision-free staging pose around the ring";
      out.total_ms = elapsed_ms();
      return out;
    }
    out.goal = staging->T_map_base;
  }
  // The plan from the start as it is, and (see pivot_start) from the start
  // turned on the spot towards the goal; the cheaper one is kept.
  struct Candidate {
    planning::PlanResult search;
    planning::Path path;
    planning::PathMetrics metrics;
    double score = std::numeric_limits<double>::infinity();
  };
  auto attempt = [&](const geometry::Pose2& from, double pivot_rad) {
    Candidate c;
    c.search = planner_->plan(from, out.goal, &cancel);
    if (!c.search.ok()) return c;
    c.path = planning::smooth(c.search.path, planner_->checker(),
                              params_.hybrid.min_turning_radius_m, params_.smoother);
    c.metrics = planning::measure(c.path, planner_->base_checker(), params_.hybrid.cost_penalty);
    c.score = c.metrics.length_m + params_.pivot_cost_m_per_rad * std::abs(pivot_rad) +
              params_.cusp_cost_m * c.metrics.direction_changes;
    return c;
  };
  Candidate best = attempt(job.start, 0.0);
  int iterations = best.search.iterations;
  double search_s = best.search.time_s;
  const double dx = out.goal.x - job.start.x, dy = out.goal.y - job.start.y;
  const double toward = std::hypot(dx, dy) < 0.3 ? out.goal.yaw : std::atan2(dy, dx);
  const double pivot = geometry::angle_diff(toward, job.start.yaw);
  if (params_.pivot_start && std::abs(pivot) > 0.25 * geometry::kPi) {
    const geometry::Pose2 turned{job.start.x, job.start.y, toward};
    const geometry::Pose2 turn[2] = {job.start, turned};
    if (!planner_->checker().motion_collides(turn, false)) {
      Candidate c = attempt(turned, pivot);
      iterations += c.search.iterations;
      search_s += c.search.time_s;
      if (c.score < best.score) best = std::move(c);
    }
  }
  // Turn on the spot, straight, turn on the spot.
  const double dist = std::hypot(dx, dy);
  if (params_.pivot_start && dist <= params_.straight_max_m) {
    const double bearing = dist < 1e-3 ? out.goal.yaw : std::atan2(dy, dx);
    std::vector<geometry::Pose2> sweep{job.start, {job.start.x, job.start.y, bearing}};
    planning::Path line;
    const int n = std::max(1, static_cast<int>(std::ceil(dist / params_.smoother.spacing_m)));
    for (int k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      line.push_back({job.start.x + t * dx, job.start.y + t * dy, bearing, false, 0.0});
    }
    line.push_back({out.goal.x, out.goal.y, out.goal.yaw, false, 0.0});
    sweep.push_back({out.goal.x, out.goal.y, bearing});
    sweep.push_back(out.goal);
    if (!planner_->checker().motion_collides(sweep, false)) {
      Candidate c;
      c.search.status = planning::PlanStatus::kFound;
      c.search.message = "found (turn, straight, turn)";
      c.metrics = planning::measure(line, planner_->base_checker(), params_.hybrid.cost_penalty);
      c.score = c.metrics.length_m + params_.pivot_cost_m_per_rad *
                                         (std::abs(geometry::angle_diff(bearing, job.start.yaw)) +
                                          std::abs(geometry::angle_diff(out.goal.yaw, bearing)));
      c.path = std::move(line);
      if (c.score < best.score) best = std::move(c);
    }
  }
  out.status = best.search.status;
  out.message = best.search.message;
  out.iterations = iterations;
  out.search_ms = search_s * 1e3;
  if (best.search.ok()) {
    out.start = best.path.empty() ? job.start
                                  : geometry::Pose2{best.path.front().x, best.path.front().y,
                                                    best.path.front().yaw};
    out.path = std::move(best.path);
    out.metrics = best.metrics;
    out.cost_m = best.score;
  }
  out.total_ms = elapsed_ms();
  return out;
}

}  // namespace we::navigation
