#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>

namespace we::time {

/// A point in time as the duration since the clock's epoch (the start of the
/// run for both clocks), in integer nanoseconds so that periodic deadlines add
/// up exactly.
using Time = std::chrono::nanoseconds;

// Division, not multiplication by 1e-9: whole seconds come out exact.
inline constexpr double to_seconds(Time t) { return static_cast<double>(t.count()) / 1e9; }
inline constexpr Time from_seconds(double s) {
  return Time(static_cast<std::int64_t>(s * 1e9 + (s >= 0 ? 0.5 : -0.5)));
}

/// Source of "now" for the robot loop. The same core code runs on a steady
/// (real) clock on the robot and on a simulated clock in the twin.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual Time now() const = 0;
  /// True when time only moves because the executor advances it.
  virtual bool simulated() const = 0;
};

/// Real time: std::chrono::steady_clock since construction.
class SteadyClock final : public Clock {
 public:
  SteadyClock() : start_(std::chrono::steady_clock::now()) {}
  Time now() const override {
    return std::chrono::duration_cast<Time>(std::chrono::steady_clock::now() - start_);
  }
  bool simulated() const override { return false; }

 private:
  std::chrono::steady_clock::time_point start_;
};

/// Simulated time, advanced by the executor. Reading is thread-safe.
class SimClock final : public Clock {
 public:
  Time now() const override { return Time(ns_.load(std::memory_order_acquire)); }
  bool simulated() const override { return true; }
  /// Moves time forward to `t`. Throws std::logic_error if `t` is in the past.
  void advance_to(Time t);

 private:
  std::atomic<std::int64_t> ns_{0};
};

}  // namespace we::time
