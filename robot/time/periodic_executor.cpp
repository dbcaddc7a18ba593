#include "robot/time/periodic_executor.hpp"

#include <pthread.h>
#include <sched.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace we::time {

std::vector<std::string> ExecutorParams::validate() const {
  std::vector<std::string> errors;
  if (!(speed_factor > 0.0) || !std::isfinite(speed_factor)) {
    std::ostringstream m;
    m << "speed_factor: must be a positive number (got " << speed_factor << ")";
    errors.push_back(m.str());
  }
  if (realtime_priority < 0 || realtime_priority > 99)
    errors.push_back("realtime_priority: must be within [0, 99] (got " +
                     std::to_string(realtime_priority) + ")");
  return errors;
}

Time PeriodicExecutor::Entry::deadline() const {
  return origin + Time(std::llround(static_cast<double>(tick) * 1e9 / stats.rate_hz));
}

Time PeriodicExecutor::Entry::period() const { return Time(std::llround(1e9 / stats.rate_hz)); }

PeriodicExecutor::PeriodicExecutor(Clock& clock, ExecutorParams params)
    : clock_(clock), params_(params) {
  if (auto errors = params.validate(); !errors.empty()) {
    throw std::invalid_argument("executor: " + errors.front());
  }
  if (clock.simulated()) {
    sim_clock_ = dynamic_cast<SimClock*>(&clock);
    if (sim_clock_ == nullptr)
      throw std::invalid_argument("executor: simulated clock must be a SimClock");
  } else if (params.mode == ExecutorMode::kLockstep || params.speed_factor != 1.0) {
    throw std::invalid_argument("executor: lockstep or sped-up execution needs a simulated clock");
  }
}

std::size_t PeriodicExecutor::add_task(std::string name, double rate_hz, Task task) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) {
    std::ostringstream m;
    m << "executor: task '" << name << "' needs a positive rate (got " << rate_hz << " Hz)";
    throw std::invalid_argument(m.str());
  }
  Entry e;
  e.fn = std::move(task);
  e.origin = clock_.now();
  e.stats.name = std::move(name);
  e.stats.rate_hz = rate_hz;
  tasks_.push_back(std::move(e));
  std::lock_guard lock(mutex_);
  stats_snapshot_.push_back(tasks_.back().stats);
  return tasks_.size() - 1;
}

void PeriodicExecutor::run_for(Time duration) { run_until(clock_.now() + duration, true); }

void PeriodicExecutor::run() {
  if (params_.realtime_priority > 0 && params_.mode == ExecutorMode::kPaced) {
    sched_param sp{};
    sp.sched_priority = params_.realtime_priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    std::lock_guard lock(mutex_);
    realtime_error_ = rc == 0 ? "" : std::strerror(rc);
  }
  run_until(Time::max(), false);
}

std::string PeriodicExecutor::realtime_error() const {
  std::lock_guard lock(mutex_);
  return realtime_error_;
}

void PeriodicExecutor::stop() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
}

bool PeriodicExecutor::stopped() const {
  std::lock_guard lock(mutex_);
  return stop_;
}

void PeriodicExecutor::post(std::function<void()> fn) {
  {
    std::lock_guard lock(mutex_);
    posted_.push_back(std::move(fn));
  }
  cv_.notify_all();
}

void PeriodicExecutor::drain_posted() {
  std::vector<std::function<void()>> batch;
  {
    std::lock_guard lock(mutex_);
    batch.swap(posted_);
  }
  for (auto& fn : batch) fn();
}

Time PeriodicExecutor::lateness(Time deadline) const {
  if (params_.mode == ExecutorMode::kLockstep) return Time(0);
  const auto wall_elapsed = std::chrono::steady_clock::now() - wall0_;
  const auto mapped_now =
      t0_ + Time(static_cast<std::int64_t>(std::chrono::duration_cast<Time>(wall_elapsed).count() *
                                           params_.speed_factor));
  return mapped_now - deadline;
}

bool PeriodicExecutor::wait_until(Time t) {
  if (params_.mode == ExecutorMode::kLockstep) {
    drain_posted();
    if (sim_clock_->now() < t) sim_clock_->advance_to(t);
    return !stopped();
  }
  const auto wall_target =
      wall0_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                   std::chrono::duration<double>(to_seconds(t - t0_) / params_.speed_factor));
  std::unique_lock lock(mutex_);
  while (true) {
    if (stop_) return false;
    if (!posted_.empty()) {
      lock.unlock();
      drain_posted();
      lock.lock();
      continue;
    }
    if (std::chrono::steady_clock::now() >= wall_target) break;
    cv_.wait_until(lock, wall_target);
  }
  lock.unlock();
  if (sim_clock_ != nullptr && sim_clock_->now() < t) sim_clock_->advance_to(t);
  return true;
}

void PeriodicExecutor::run_until(Time end, bool bounded) {
  wall0_ = std::chrono::steady_clock::now();
  t0_ = clock_.now();
  while (!stopped()) {
    drain_posted();
    Time next = Time::max();
    for (const auto& e : tasks_) next = std::min(next, e.deadline());
    if (bounded && next >= end) {
      if (end > clock_.now()) wait_until(end);
      break;
    }
    if (next == Time::max()) {  // no tasks: just wait for stop or posts
      if (!wait_until(clock_.now() + std::chrono::milliseconds(100))) break;
      continue;
    }
    if (!wait_until(next)) break;
    const Time now_loop = sim_clock_ != nullptr ? sim_clock_->now() : clock_.now();
    for (std::size_t i = 0; i < tasks_.size(); ++i) {
      Entry& e = tasks_[i];
      if (e.deadline() > now_loop) continue;
      const Time late = lateness(e.deadline());
      const Time period = e.period();
      if (late > period) {
        const std::int64_t skipped = late.count() / period.count();
        e.tick += skipped;
        e.stats.overruns += static_cast<std::uint64_t>(skipped);
      }
      const double late_wall_s =
          std::max(0.0, std::chrono::duration<double>(late).count() / params_.speed_factor);
      std::size_t bucket = 0;
      while (bucket < TaskStats::kLateBounds.size() && late_wall_s > TaskStats::kLateBounds[bucket])
        ++bucket;
      ++e.stats.late_histogram[bucket];
      e.stats.max_late_wall_s = std::max(e.stats.max_late_wall_s, late_wall_s);
      const auto w0 = std::chrono::steady_clock::now();
      e.fn(clock_.now());
      const double dt =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
      ++e.tick;
      ++e.stats.runs;
      e.stats.total_run_wall_s += dt;
      e.stats.max_run_wall_s = std::max(e.stats.max_run_wall_s, dt);
      std::lock_guard lock(mutex_);
      stats_snapshot_[i] = e.stats;
    }
  }
}

std::vector<TaskStats> PeriodicExecutor::stats() const {
  std::lock_guard lock(mutex_);
  return stats_snapshot_;
}

std::uint64_t PeriodicExecutor::total_overruns() const {
  std::lock_guard lock(mutex_);
  std::uint64_t n = 0;
  for (const auto& s : stats_snapshot_) n += s.overruns;
  return n;
}

}  // namespace we::time
