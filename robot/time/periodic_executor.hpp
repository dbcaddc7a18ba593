#pragma once

#include <array>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "robot/time/clock.hpp"

namespace we::time {

enum class ExecutorMode {
  /// Time follows the wall clock times `speed_factor`; the loop sleeps until
  /// each deadline. The only mode for a SteadyClock (with factor 1).
  kPaced,
  /// Simulated time jumps straight to the next deadline: as fast as possible.
  kLockstep,
};

struct ExecutorParams {
  ExecutorMode mode = ExecutorMode::kPaced;
  /// Simulated seconds per wall-clock second in paced mode (1 = real time).
  double speed_factor = 1.0;
  /// 1-99: run() puts its thread under SCHED_FIFO at this priority (paced
  /// mode), so the loop keeps its period while the server is loaded; needs
  /// CAP_SYS_NICE (or root). 0: the default scheduler.
  int realtime_priority = 0;

  /// Problems as "field: message (value)"; empty when valid.
  std::vector<std::string> validate() const;
};

/// Counters of one periodic task. A tick overruns when the loop reaches it
/// more than one period after its deadline (the task, or another one, took too
/// long); overrun ticks are skipped, not run in a burst, so a late task keeps
/// its phase. Wall times are measured around each run.
struct TaskStats {
  /// Upper bounds of the lateness histogram's buckets [s of wall clock];
  /// the last bucket takes everything later.
  static constexpr std::array<double, 10> kLateBounds = {1e-4, 2.5e-4, 5e-4, 1e-3, 2e-3,
                                                         5e-3, 1e-2,   2e-2, 5e-2, 1e-1};
  std::string name;
  double rate_hz = 0.0;
  std::uint64_t runs = 0;
  std::uint64_t overruns = 0;
  double max_run_wall_s = 0.0;
  double total_run_wall_s = 0.0;
  /// How late each run started after its deadline, in wall-clock time
  /// (paced mode; zero in lockstep): the loop's period jitter.
  std::array<std::uint64_t, kLateBounds.size() + 1> late_histogram{};
  double max_late_wall_s = 0.0;
};

/// Single-threaded periodic scheduler for the robot loop (DESIGN.md section 4):
/// runs each task at its rate against a Clock. Ticks due at the same time run
/// in the order the tasks were added, so a run is deterministic for a seed.
/// Functions posted from other threads run on the loop before the next tick.
class PeriodicExecutor {
 public:
  using Task = std::function<void(Time now)>;

  /// Throws std::invalid_argument for invalid params or a lockstep/sped-up
  /// executor on a clock that is not simulated.
  PeriodicExecutor(Clock& clock, ExecutorParams params);

  /// Adds a task ticking at `rate_hz` from the current time on. Call before
  /// running. Returns its index into stats().
  std::size_t add_task(std::string name, double rate_hz, Task task);

  /// Runs ticks with deadlines in [now, now + duration) in the calling thread,
  /// then leaves the clock at now + duration. Returns early after stop().
  void run_for(Time duration);
  /// Runs until stop() is called (from a task, a posted function or another thread).
  void run();
  /// After run() started: "" when the thread got its real-time priority (or
  /// none was asked), else why not (e.g. "Operation not permitted").
  std::string realtime_error() const;
  /// Thread-safe; wakes a sleeping loop.
  void stop();
  bool stopped() const;
  /// Thread-safe: `fn` runs on the loop thread before the next tick.
  void post(std::function<void()> fn);

  std::vector<TaskStats> stats() const;
  std::uint64_t total_overruns() const;
  const ExecutorParams& params() const { return params_; }
  Clock& clock() { return clock_; }

 private:
  struct Entry {
    Task fn;
    std::int64_t tick = 0;  // index of the next tick
    Time origin{0};         // time of tick 0
    TaskStats stats;
    Time deadline() const;
    Time period() const;
  };
  void run_until(Time end, bool bounded);
  /// Waits (or jumps) until `t`; returns false if stopped first.
  bool wait_until(Time t);
  void drain_posted();
  Time lateness(Time deadline) const;

  Clock& clock_;
  SimClock* sim_clock_ = nullptr;
  ExecutorParams params_;
  std::vector<Entry> tasks_;

  mutable std::mutex mutex_;  // guards posted_, stop_, stats snapshot
  std::condition_variable cv_;
  std::vector<std::function<void()>> posted_;
  bool stop_ = false;
  std::string realtime_error_;
  std::vector<TaskStats> stats_snapshot_;

  // Paced mode maps loop time to the wall clock: wall = wall0 + (t - t0) / factor.
  std::chrono::steady_clock::time_point wall0_;
  Time t0_{0};
};

}  // namespace we::time
