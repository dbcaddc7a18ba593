#include "db/record_writer.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "db/database.hpp"
#include "db/migrations.hpp"
#include "tests/test_paths.hpp"

namespace we::db {
namespace {

std::int64_t count(const std::filesystem::path& path, const std::string& sql) {
  Database db(path);
  auto st = db.prepare(sql);
  st.step();
  return st.column_int(0);
}

runtime::PoseRecord pose(double t) {
  runtime::PoseRecord p;
  p.t_s = t;
  p.x = t;
  p.y = -t;
  return p;
}

std::filesystem::path fresh_db(const test::TempDir& dir) {
  const auto path = dir.path() / "w.db";
  Database db(path);
  migrate(db);
  return path;
}

TEST(RecordWriter, CommitsEverythingInBatches) {
  test::TempDir dir;
  const auto path = fresh_db(dir);
  RecordWriter w(path, {100000, 500, 0.05});
  for (int i = 0; i < 20000; ++i) ASSERT_TRUE(w.offer(pose(i)));
  w.offer(runtime::EventRecord{{1.0, runtime::EventLevel::kWarning, "test", "hello"}});
  w.flush();
  const auto s = w.stats();
  EXPECT_EQ(s.poses_written, 20000u);
  EXPECT_EQ(s.events_written, 1u);
  EXPECT_EQ(s.dropped, 0u);
  EXPECT_LE(s.max_batch, 500u);
  EXPECT_GE(s.batches, 40u);
  EXPECT_EQ(count(path, "SELECT count(*) FROM poses"), 20000);
  EXPECT_EQ(
      count(path, "SELECT count(*) FROM events WHERE level = 'warning' AND message = 'hello'"), 1);
  EXPECT_EQ(count(path, "SELECT CAST(max(x_m) AS INTEGER) FROM poses"), 19999);
}

TEST(RecordWriter, UnderLoadOfferNeverBlocksAndCountsDrops) {
  test::TempDir dir;
  const auto path = fresh_db(dir);
  RecordWriter w(path, {1000, 200, 0.05});
  // A producer much faster than the disk: the queue fills, offers fail fast.
  const int n = 200000;
  int accepted = 0;
  std::vector<double> offer_s;
  offer_s.reserve(n);
  for (int i = 0; i < n; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    accepted += w.offer(pose(i)) ? 1 : 0;
    offer_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  w.flush();
  const auto s = w.stats();
  EXPECT_EQ(s.poses_written + s.dropped, static_cast<std::uint64_t>(n));
  EXPECT_EQ(s.poses_written, static_cast<std::uint64_t>(accepted));
  EXPECT_GT(s.dropped, 0u);
  EXPECT_EQ(count(path, "SELECT count(*) FROM poses"), accepted);
  // No offer waits on a commit (a commit takes milliseconds, an offer
  // microseconds). The 99.9th percentile, not the worst: on a shared 2-core
  // machine the scheduler may preempt this thread for tens of ms at any time.
  std::nth_element(offer_s.begin(), offer_s.begin() + n / 1000 * 999, offer_s.end());
  EXPECT_LT(offer_s[static_cast<std::size_t>(n / 1000 * 999)], 0.002);
}

TEST(RecordWriter, ConcurrentProducersLoseNothingWithRoom) {
  test::TempDir dir;
  const auto path = fresh_db(dir);
  RecordWriter w(path, {50000, 1000, 0.1});
  std::vector<std::thread> producers;
  for (int p = 0; p < 4; ++p) {
    producers.emplace_back([&w, p] {
      for (int i = 0; i < 5000; ++i) {
        while (!w.offer(pose(p * 10000 + i))) std::this_thread::yield();
      }
    });
  }
  for (auto& t : producers) t.join();
  w.stop();
  EXPECT_EQ(count(path, "SELECT count(*) FROM poses"), 20000);
  EXPECT_EQ(count(path, "SELECT count(DISTINCT t_s) FROM poses"), 20000);
  EXPECT_FALSE(w.offer(pose(1)));  // stopped: refused, not blocked
}

TEST(RecordWriter, RejectsBadParamsAndPaths) {
  test::TempDir dir;
  EXPECT_THROW(RecordWriter(fresh_db(dir), {0, 10, 0.1}), std::invalid_argument);
  EXPECT_THROW(RecordWriter(fresh_db(dir), {10, 10, 0.0}), std::invalid_argument);
  EXPECT_THROW(RecordWriter("/nonexistent-dir/x.db", {}), DbError);
}

}  // namespace
}  // namespace we::db
