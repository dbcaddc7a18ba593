#include "robot/time/periodic_executor.hpp"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace we::time {
namespace {

using std::chrono::milliseconds;
using std::chrono::seconds;

TEST(PeriodicExecutor, LockstepRunsEachTaskAtItsRate) {
  SimClock clock;
  PeriodicExecutor ex(clock, {ExecutorMode::kLockstep, 1.0});
  std::vector<int> counts(5, 0);
  const double rates[] = {250, 50, 30, 20, 5};
  for (int i = 0; i < 5; ++i)
    ex.add_task("t" + std::to_string(i), rates[i], [&counts, i](Time) { ++counts[i]; });
  ex.run_for(seconds(10));
  EXPECT_EQ(counts[0], 2500);
  EXPECT_EQ(counts[1], 500);
  EXPECT_EQ(counts[2], 300);
  EXPECT_EQ(counts[3], 200);
  EXPECT_EQ(counts[4], 50);
  EXPECT_EQ(clock.now(), seconds(10));
  EXPECT_EQ(ex.total_overruns(), 0u);
}

TEST(PeriodicExecutor, LockstepTicksSeeTheirDeadlineAndRunInOrder) {
  SimClock clock;
  PeriodicExecutor ex(clock, {ExecutorMode::kLockstep, 1.0});
  std::vector<std::pair<char, Time>> log;
  ex.add_task("a", 10, [&](Time now) { log.emplace_back('a', now); });
  ex.add_task("b", 5, [&](Time now) { log.emplace_back('b', now); });
  ex.run_for(milliseconds(250));
  ASSERT_EQ(log.size(), 5u);  // a at 0, 100, 200; b at 0, 200
  EXPECT_EQ(log[0], std::make_pair('a', Time(0)));
  EXPECT_EQ(log[1], std::make_pair('b', Time(0)));
  EXPECT_EQ(log[2], std::make_pair('a', Time(milliseconds(100))));
  EXPECT_EQ(log[3], std::make_pair('a', Time(milliseconds(200))));
  EXPECT_EQ(log[4], std::make_pair('b', Time(milliseconds(200))));
}

TEST(PeriodicExecutor, LockstepIsMuchFasterThanRealTime) {
  SimClock clock;
  PeriodicExecutor ex(clock, {ExecutorMode::kLockstep, 1.0});
  int n = 0;
  ex.add_task("fast", 250, [&](Time) { ++n; });
  const auto t0 = std::chrono::steady_clock::now();
  ex.run_for(seconds(60));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(n, 15000);
  EXPECT_LT(wall, 6.0);  // at least 10x real time even on a loaded machine
}

TEST(PeriodicExecutor, PacedFollowsTheWallClockTimesTheSpeedFactor) {
  SimClock clock;
  PeriodicExecutor ex(clock, {ExecutorMode::kPaced, 4.0});
  int n = 0;
  ex.add_task("t", 50, [&](Time) { ++n; });
  const auto t0 = std::chrono::steady_clock::now();
  ex.run_for(seconds(2));  // 2 s of sim time at 4x: 0.5 s of wall time
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // A tick more than one period (5 ms of wall time here) late on a loaded
  // machine is skipped and counted, never lost silently.
  EXPECT_EQ(n + static_cast<int>(ex.total_overruns()), 100);
  EXPECT_GE(n, 90);
  EXPECT_GE(wall, 0.45);
  EXPECT_LT(wall, 1.5);
}

TEST(PeriodicExecutor, PacedOnSteadyClockSleepsUntilDeadlines) {
  SteadyClock clock;
  PeriodicExecutor ex(clock, {ExecutorMode::kPaced, 1.0});
  int n = 0;
  ex.add_task("t", 20, [&](Time) { ++n; });
  const auto t0 = std::chrono::steady_clock::now();
  ex.run_for(milliseconds(300));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Ticks at 0, 50, ..., 250 ms after the task was added; the window starts a
  // few microseconds later, so the one at 300 ms may fall inside it too.
  const int due = n + static_cast<int>(ex.total_overruns());
  EXPECT_GE(due, 6);
  EXPECT_LE(due, 7);
  EXPECT_GE(n, 4);
  EXPECT_GE(wall, 0.28);
}

TEST(PeriodicExecutor, PacedTicksRecordHowLateTheyStartedInWallTime) {
  SteadyClock clock;
  PeriodicExecutor ex(clock, {ExecutorMode::kPaced, 1.0});
  // Both due together; the first takes 4 ms, so the second starts at least
  // 4 ms after its deadline every time.
  ex.add_task("slow", 50, [](Time) { std::this_thread::sleep_for(std::chrono::milliseconds(4)); });
  ex.add_task("after", 50, [](Time) {});
  ex.run_for(milliseconds(200));
  const auto stats = ex.stats();
  const auto& after = stats[1];
  ASSERT_GE(after.runs, 8u);
  std::uint64_t counted = 0, late = 0;
  for (std::size_t b = 0; b < after.late_histogram.size(); ++b) {
    counted += after.late_histogram[b];
    // Buckets above 2 ms (bounds index 4 is 2e-3 s).
    if (b > 4) late += after.late_histogram[b];
  }
  EXPECT_EQ(counted, after.runs);
  EXPECT_EQ(late, after.runs);
  EXPECT_GE(after.max_late_wall_s, 0.004);
  EXPECT_LT(stats[0].max_late_wall_s, after.max_late_wall_s);
}

TEST(PeriodicExecutor, ARealTimePriorityOutsideOneToNinetyNineIsRefused) {
  ExecutorParams p;
  p.realtime_priority = 20;
  EXPECT_TRUE(p.validate().empty());
  p.realtime_priority = 100;
  ASSERT_EQ(p.validate().size(), 1u);
  EXPECT_NE(p.validate()[0].find("realtime_priority"), std::string::npos);
  p.realtime_priority = -1;
  EXPECT_EQ(p.validate().size(), 1u);
}

TEST(PeriodicExecutor, SlowTaskIsCountedAsOverrunAndSkipsTicks) {
  SimClock clock;
  PeriodicExecutor ex(clock, {ExecutorMode::kPaced, 1.0});
  int slow_runs = 0;
  ex.add_task("slow", 100, [&](Time) {  // 10 ms period, takes 35 ms
    ++slow_runs;
    std::this_thread::sleep_for(milliseconds(35));
  });
  ex.run_for(milliseconds(400));
  const auto stats = ex.stats();
  ASSERT_EQ(stats.size(), 1u);
  EXPECT_EQ(stats[0].runs, static_cast<std::uint64_t>(slow_runs));
  EXPECT_LT(slow_runs, 15);  // 40 ticks were due; most were skipped
  EXPECT_GE(stats[0].overruns, 20u);
  EXPECT_GE(stats[0].max_run_wall_s, 0.035);
  EXPECT_EQ(ex.total_overruns(), stats[0].overruns);
}

TEST(PeriodicExecutor, PostedFunctionsRunOnTheLoopAndStopEndsRun) {
  SimClock clock;
  PeriodicExecutor ex(clock, {ExecutorMode::kPaced, 1.0});
  std::thread::id loop_id;
  ex.add_task("t", 100, [&](Time) { loop_id = std::this_thread::get_id(); });
  std::thread loop([&] { ex.run(); });
  std::thread::id posted_id;
  std::atomic<bool> ran{false};
  ex.post([&] {
    posted_id = std::this_thread::get_id();
    ran = true;
  });
  for (int i = 0; i < 200 && !ran; ++i) std::this_thread::sleep_for(milliseconds(5));
  ex.stop();
  loop.join();
  EXPECT_TRUE(ran);
  EXPECT_EQ(posted_id, loop_id);
  EXPECT_TRUE(ex.stopped());
}

TEST(PeriodicExecutor, RejectsBadRatesAndLockstepOnRealClock) {
  SteadyClock steady;
  EXPECT_THROW(PeriodicExecutor(steady, {ExecutorMode::kLockstep, 1.0}), std::invalid_argument);
  EXPECT_THROW(PeriodicExecutor(steady, {ExecutorMode::kPaced, 2.0}), std::invalid_argument);
  SimClock sim;
  EXPECT_THROW(PeriodicExecutor(sim, {ExecutorMode::kPaced, 0.0}), std::invalid_argument);
  PeriodicExecutor ex(sim, {ExecutorMode::kLockstep, 1.0});
  EXPECT_THROW(ex.add_task("bad", 0.0, [](Time) {}), std::invalid_argument);
  EXPECT_THROW(ex.add_task("bad", -5.0, [](Time) {}), std::invalid_argument);
}

TEST(SimClock, NeverGoesBack) {
  SimClock c;
  c.advance_to(seconds(2));
  EXPECT_EQ(c.now(), seconds(2));
  EXPECT_THROW(c.advance_to(seconds(1)), std::logic_error);
}

}  // namespace
}  // namespace we::time
