#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <optional>

namespace we::server {

/// A bounded queue of jobs for one service thread (the scheduler's, the
/// login service's): any thread pushes, the service thread waits and pops.
/// Closing refuses new jobs; those already queued can still be popped, so
/// every request gets its answer.
template <class Job>
class JobQueue {
 public:
  explicit JobQueue(std::size_t capacity) : capacity_(capacity) {}

  /// False when the queue is full or closed.
  bool push(Job job) {
    {
      std::lock_guard lock(mutex_);
      if (closed_ || jobs_.size() >= capacity_) return false;
      jobs_.push_back(std::move(job));
    }
    cv_.notify_all();
    return true;
  }
  /// The oldest job, or empty when none waits.
  std::optional<Job> pop() {
    std::lock_guard lock(mutex_);
    if (jobs_.empty()) return std::nullopt;
    std::optional<Job> job(std::move(jobs_.front()));
    jobs_.pop_front();
    return job;
  }
  /// Blocks until a job waits or the queue is closed.
  void wait() {
    std::unique_lock lock(mutex_);
    cv_.wait(lock, [this] { return closed_ || !jobs_.empty(); });
  }
  /// Blocks until a job waits, the queue is closed, or `deadline`.
  void wait_until(std::chrono::steady_clock::time_point deadline) {
    std::unique_lock lock(mutex_);
    cv_.wait_until(lock, deadline, [this] { return closed_ || !jobs_.empty(); });
  }
  void close() {
    {
      std::lock_guard lock(mutex_);
      closed_ = true;
    }
    cv_.notify_all();
  }
  bool closed() const {
    std::lock_guard lock(mutex_);
    return closed_;
  }
  bool empty() const {
    std::lock_guard lock(mutex_);
    return jobs_.empty();
  }

 private:
  std::size_t capacity_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Job> jobs_;
  bool closed_ = false;
};

}  // namespace we::server
