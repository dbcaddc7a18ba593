#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <random>

#include "tests/db/kill_harness.hpp"
#include "tests/test_paths.hpp"

namespace we::db {
namespace {

// The short form of the crash test (the long one, 200+ kills, is
// build/bench/storage_crash_bench): one file through 25 SIGKILLs at seeded
// random moments of heavy writing (kRate); every time it opens intact and holds
// every record that was acknowledged as committed.
// 20,000 records/s: about 3,000 times what the robot loop writes (poses at
// 5 Hz, two analyzers at 1 Hz), 400 records in every 20 ms flush interval.
constexpr double kRate = 20000.0;

TEST(CrashSafety, KilledMidWriteTheFileIsIntactAndHoldsEveryAcknowledgedRecord) {
  test::TempDir dir;
  const auto path = dir.path() / "crash.db";
  test_harness::prepare_file(path);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> delay_us(30000, 300000);
  std::uint64_t worst_window = 0;
  int acknowledged_rounds = 0;
  const int kills = 25;
  for (int round = 0; round < kills; ++round) {
    const auto r =
        test_harness::kill_round(path, round, std::chrono::microseconds(delay_us(rng)), kRate);
    SCOPED_TRACE("round " + std::to_string(round) + r.detail);
    ASSERT_TRUE(r.child_ran);
    ASSERT_TRUE(r.intact);
    EXPECT_EQ(r.missing, 0u) << "acknowledged " << r.acknowledged;
    EXPECT_GE(r.present_max, r.acknowledged);
    EXPECT_LE(r.acknowledged, r.offered);
    acknowledged_rounds += r.acknowledged > 0 ? 1 : 0;
    worst_window = std::max(worst_window, r.offered - r.acknowledged);
  }
  // The writer had time to commit in most rounds: the check above was not vacuous.
  EXPECT_GE(acknowledged_rounds, kills / 2);
  std::cout << "  " << kills
            << " kills, largest window offered but not acknowledged: " << worst_window
            << " records\n";
}

}  // namespace
}  // namespace we::db
