#include "robot/navigation/planning_service.hpp"

#include <chrono>
#include <cmath>

#include "robot/common/checks.hpp"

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
  execute(entry);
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
  execute(entry);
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
    execute(entry);
    lock.lock();
    running_ = false;
    running_id_ = 0;
  }
}

void PlanningService::execute(Entry& entry) {
  std::lock_guard exec(execute_mutex_);
  if (entry.work) {
    entry.work();
    return;
  }
  PlanOutcome out = plan(entry.id, entry.job, cancel_running_);
  if (entry.done) entry.done(std::move(out));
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
  auto r = planner_->plan(job.start, out.goal, &cancel);
  out.status = r.status;
  out.message = r.message;
  out.iterations = r.iterations;
  out.search_ms = r.time_s * 1e3;
  if (r.ok()) {
    out.path = planning::smooth(r.path, planner_->checker(), params_.hybrid.min_turning_radius_m,
                                params_.smoother);
    out.metrics = planning::measure(out.path, planner_->checker(), params_.hybrid.cost_penalty);
  }
  out.total_ms = elapsed_ms();
  return out;
}

}  // namespace we::navigation
