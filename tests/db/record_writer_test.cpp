#include "db/record_writer.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/fs.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <thread>

#include "db/database.hpp"
#include "db/migrations.hpp"
#include "db/site_repository.hpp"
#include "tests/db/history_fixture.hpp"
#include "tests/db/scalar_query.hpp"
#include "tests/test_paths.hpp"

namespace we::db {
namespace {

using namespace std::chrono_literals;

using test_util::count;

runtime::PoseRecord pose(double t) {
  runtime::PoseRecord p;
  p.t_s = t;
  p.x = t;
  p.y = -t;
  return p;
}

runtime::GasSampleRecord sample(double t) {
  runtime::GasSampleRecord g;
  g.visit_key = "none";
  g.analyzer = "LI-7810";
  g.t_s = t;
  g.co2_ppm = 420.0 + t;
  return g;
}

runtime::EventRecord event(const std::string& message) {
  return runtime::EventRecord{{1.0, runtime::EventLevel::kInfo, "test", message}};
}

std::filesystem::path fresh_db(const test::TempDir& dir, const std::string& name = "w.db") {
  const auto path = dir.path() / name;
  Database db(path);
  migrate(db);
  return path;
}

WriterParams fast_params() {
  WriterParams p;
  p.flush_interval_s = 0.02;
  p.retry_initial_s = 0.02;
  p.retry_max_s = 0.1;
  p.busy_timeout_ms = 50;
  return p;
}

/// Polls `pred` every 10 ms for at most `limit`.
template <class Pred>
bool eventually(Pred pred, std::chrono::milliseconds limit = 10000ms) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return pred();
}

TEST(RecordWriter, CommitsEverythingInBatchesAndAcknowledgesIt) {
  test::TempDir dir;
  const auto path = fresh_db(dir);
  WriterParams p;
  p.pose_capacity = 100000;  // room for all: no thinning
  p.batch_max = 500;
  p.flush_interval_s = 0.05;
  RecordWriter w(path, p);
  std::uint64_t last = 0;
  for (int i = 0; i < 20000; ++i) {
    const auto seq = w.offer_seq(pose(i));
    ASSERT_EQ(seq, last + 1);  // every accepted record numbered, in order
    last = seq;
  }
  w.offer(runtime::EventRecord{{1.0, runtime::EventLevel::kWarning, "test", "hello"}});
  ASSERT_TRUE(w.flush());
  const auto s = w.stats();
  EXPECT_EQ(s.of(RecordKind::kPose).written, 20000u);
  EXPECT_EQ(s.of(RecordKind::kEvent).written, 1u);
  EXPECT_EQ(s.dropped(), 0u);
  EXPECT_EQ(s.last_seq, 20001u);
  EXPECT_EQ(s.committed_seq, 20001u);
  EXPECT_EQ(w.health().committed_seq, 20001u);
  EXPECT_LE(s.max_batch, 500u);
  EXPECT_GE(s.batches, 40u);
  EXPECT_GT(s.max_commit_s, 0.0);
  EXPECT_EQ(count(path, "SELECT count(*) FROM poses"), 20000);
  EXPECT_EQ(
      count(path, "SELECT count(*) FROM events WHERE level = 'warning' AND message = 'hello'"), 1);
  EXPECT_EQ(count(path, "SELECT CAST(max(x_m) AS INTEGER) FROM poses"), 19999);
}

// A producer much faster than the disk: poses are thinned and then refused,
// the science records among them are all kept, and no offer waits on a commit.
TEST(RecordWriter, UnderLoadPosesGoFirstAndOfferNeverBlocks) {
  test::TempDir dir;
  const auto path = fresh_db(dir);
  WriterParams p;
  p.pose_capacity = 1000;
  p.batch_max = 200;
  p.flush_interval_s = 0.05;
  RecordWriter w(path, p);
  const int n = 200000;
  int accepted_poses = 0;
  int samples = 0;
  std::vector<double> offer_s;
  offer_s.reserve(n);
  for (int i = 0; i < n; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    if (i % 100 == 0) {
      ASSERT_TRUE(w.offer(sample(i))) << "a gas sample refused at " << i;
      ++samples;
    } else {
      accepted_poses += w.offer(pose(i)) ? 1 : 0;
    }
    offer_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  ASSERT_TRUE(w.flush());
  const auto s = w.stats();
  const auto& poses = s.of(RecordKind::kPose);
  EXPECT_EQ(poses.written + poses.dropped, static_cast<std::uint64_t>(n - samples));
  EXPECT_EQ(poses.written, static_cast<std::uint64_t>(accepted_poses));
  EXPECT_GT(poses.dropped, 0u);
  EXPECT_EQ(s.of(RecordKind::kGasSample).written, static_cast<std::uint64_t>(samples));
  EXPECT_EQ(s.of(RecordKind::kGasSample).dropped, 0u);
  EXPECT_EQ(count(path, "SELECT count(*) FROM poses"), accepted_poses);
  EXPECT_EQ(count(path, "SELECT count(*) FROM gas_samples"), samples);
  // The 99.9th percentile, not the worst: on a shared 2-core machine the
  // scheduler may preempt this thread for tens of ms at any time.
  std::nth_element(offer_s.begin(), offer_s.begin() + n / 1000 * 999, offer_s.end());
  EXPECT_LT(offer_s[static_cast<std::size_t>(n / 1000 * 999)], 0.002);
}

TEST(RecordWriter, PosesAreThinnedBeforeTheyAreRefused) {
  test::TempDir dir;
  const auto path = fresh_db(dir);
  WriterParams p;
  p.pose_capacity = 100;
  p.batch_max = 100000;     // nothing is taken until the flush interval ...
  p.flush_interval_s = 10;  // ... which does not come during the test
  RecordWriter w(path, p);
  int accepted = 0;
  for (int i = 0; i < 50; ++i) accepted += w.offer(pose(i)) ? 1 : 0;
  EXPECT_EQ(accepted, 50);  // below half: every pose
  for (int i = 0; i < 50; ++i) accepted += w.offer(pose(i)) ? 1 : 0;
  EXPECT_EQ(accepted, 75);  // half to three quarters: every second
  for (int i = 0; i < 400; ++i) accepted += w.offer(pose(i)) ? 1 : 0;
  EXPECT_EQ(accepted, 100);  // then every fourth, up to the capacity
  EXPECT_TRUE(w.offer(event("science still goes in")));
}

TEST(RecordWriter, ConcurrentProducersLoseNothingWithRoom) {
  test::TempDir dir;
  const auto path = fresh_db(dir);
  WriterParams p;
  p.pose_capacity = 50000;
  p.flush_interval_s = 0.1;
  RecordWriter w(path, p);
  std::vector<std::thread> producers;
  for (int k = 0; k < 4; ++k) {
    producers.emplace_back([&w, k] {
      for (int i = 0; i < 5000; ++i) {
        while (!w.offer(pose(k * 10000 + i))) std::this_thread::yield();
      }
    });
  }
  for (auto& t : producers) t.join();
  w.stop();
  EXPECT_EQ(count(path, "SELECT count(*) FROM poses"), 20000);
  EXPECT_EQ(count(path, "SELECT count(DISTINCT t_s) FROM poses"), 20000);
  EXPECT_FALSE(w.offer(pose(1)));  // stopped: refused, not blocked
}

// A visit can end in its first record (a mission's ring skipped before it
// was ever tried); it still gets its end time. The run's row is its own
// record: a visit's end does not end the run.
TEST(RecordWriter, AVisitWhoseFirstRecordIsFinalHasAnEndAndLeavesItsRunRunning) {
  test::TempDir dir;
  const auto path = fresh_db(dir);
  {
    Database db(path);
    SiteRepository(db).upsert(fixtures::two_ring_site());
  }
  RecordWriter w(path, fast_params());
  w.offer(runtime::RunRecord{"run-1", "bog", "", "running", "", false});
  runtime::VisitRecord v;
  v.run_key = "run-1";
  v.visit_key = "run-1-A";
  v.site = "bog";
  v.ring = "A";
  v.status = "skipped";
  v.final = true;
  v.message = "low battery";
  w.offer(v);
  ASSERT_TRUE(w.flush());
  EXPECT_EQ(count(path,
                  "SELECT count(*) FROM ring_visits WHERE status = 'skipped' AND "
                  "ended_utc IS NOT NULL AND tcp_error_m IS NULL AND attempt IS NULL"),
            1);
  EXPECT_EQ(count(path, "SELECT count(*) FROM runs WHERE status = 'running' AND ended_utc IS NULL"),
            1);
  w.offer(runtime::RunRecord{"run-1", "bog", "", "aborted", "operator", true});
  ASSERT_TRUE(w.flush());
  EXPECT_EQ(count(path,
                  "SELECT count(*) FROM runs WHERE status = 'aborted' AND site = 'bog' AND "
                  "message = 'operator' AND ended_utc IS NOT NULL"),
            1);
}

// A record the database refuses (its ring is unknown, so the visit has no
// ring id) loses only itself; the rest of its batch commits.
TEST(RecordWriter, ARecordTheDatabaseRefusesLosesOnlyItself) {
  test::TempDir dir;
  const auto path = fresh_db(dir);
  RecordWriter w(path, fast_params());
  w.offer(event("before"));
  runtime::VisitRecord v;
  v.run_key = "run-1";
  v.visit_key = "run-1-X";
  v.site = "nowhere";
  v.ring = "X";
  v.status = "sampling";
  w.offer(v);
  w.offer(event("after"));
  ASSERT_TRUE(w.flush());
  const auto s = w.stats();
  EXPECT_EQ(s.of(RecordKind::kVisit).rejected, 1u);
  EXPECT_EQ(s.of(RecordKind::kEvent).written, 2u);
  EXPECT_TRUE(s.ok);
  EXPECT_EQ(count(path, "SELECT count(*) FROM events"), 2);
}

// The file is full (its size capped with max_page_count): one fault, poses
// paused, science held in memory; when room comes back everything held is
// written and nothing acknowledged is missing.
TEST(RecordWriter, AFullDiskHoldsScienceAndPausesPosesUntilThereIsRoom) {
  test::TempDir dir;
  const auto path = fresh_db(dir);
  auto p = fast_params();
  p.max_size_mb = 1.0;
  // Small batches, so the room the rolled-back pose batch leaves is less
  // than the 300 samples below need: some of them may fill it, the rest
  // must be held.
  p.batch_max = 50;
  RecordWriter w(path, p);
  for (int i = 0; i < 200000 && w.health().ok; ++i) {
    w.offer(pose(i));
    if (i % 1000 == 999) std::this_thread::sleep_for(5ms);
  }
  ASSERT_TRUE(eventually([&] { return !w.health().ok; })) << "the capped file never filled";
  EXPECT_NE(w.health().error.find("full"), std::string::npos) << w.health().error;
  EXPECT_FALSE(w.offer(pose(-1)));  // the pose log is paused
  for (int i = 0; i < 300; ++i) ASSERT_TRUE(w.offer(sample(i)));
  std::this_thread::sleep_for(300ms);  // several retries, all failing
  EXPECT_FALSE(w.health().ok);
  const auto held = w.stats().queued_science;
  EXPECT_GT(held, 100u);
  EXPECT_EQ(held + static_cast<std::uint64_t>(count(path, "SELECT count(*) FROM gas_samples")),
            300u);
  EXPECT_EQ(w.stats().of(RecordKind::kGasSample).lost, 0u);
  // Room again: another connection deletes the poses; their pages are reused.
  {
    Database other(path);
    other.exec("DELETE FROM poses");
  }
  ASSERT_TRUE(w.flush(10.0));
  EXPECT_TRUE(w.health().ok);
  EXPECT_EQ(count(path, "SELECT count(*) FROM gas_samples"), 300);
  EXPECT_GT(w.stats().failed_commits, 1u);
  EXPECT_TRUE(w.offer(pose(-2)));  // the pose log resumes
}

/// Sets or clears the immutable attribute (chattr +i), which even root
/// cannot write through; returns false where the file system or the
/// process's capabilities do not allow it.
bool set_immutable(const std::filesystem::path& path, bool on) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return false;
  int flags = 0;
  bool ok = ::ioctl(fd, FS_IOC_GETFLAGS, &flags) == 0;
  flags = on ? (flags | FS_IMMUTABLE_FL) : (flags & ~FS_IMMUTABLE_FL);
  ok = ok && ::ioctl(fd, FS_IOC_SETFLAGS, &flags) == 0;
  ::close(fd);
  return ok;
}

TEST(RecordWriter, AReadOnlyFileIsAFaultUntilItIsWritableAgain) {
  test::TempDir dir;
  const auto path = fresh_db(dir);
  // Root ignores permission bits, so as root the file is made immutable.
  const bool root = ::geteuid() == 0;
  if (root ? !set_immutable(path, true) : ::chmod(path.c_str(), 0444) != 0)
    GTEST_SKIP() << "cannot make " << path << " read-only here (root without CAP_LINUX_IMMUTABLE?)";
  {
    RecordWriter w(path, fast_params());
    for (int i = 0; i < 10; ++i) ASSERT_TRUE(w.offer(event("held " + std::to_string(i))));
    const bool faulted = eventually([&] { return !w.health().ok; });
    const std::string error = w.health().error;
    const bool restored = root ? set_immutable(path, false) : ::chmod(path.c_str(), 0644) == 0;
    ASSERT_TRUE(restored);
    ASSERT_TRUE(faulted) << "a write to a read-only file did not fail";
    EXPECT_NE(error.find("readonly"), std::string::npos) << error;
    ASSERT_TRUE(w.flush(10.0));
    EXPECT_TRUE(w.health().ok);
  }
  EXPECT_EQ(count(path, "SELECT count(*) FROM events WHERE message LIKE 'held %'"), 10);
}

/// Another process that holds the write lock of `path` (BEGIN IMMEDIATE, one
/// event inserted) for `hold_us`, then commits. The constructor returns once
/// the lock is held; exit_status() waits for the process.
class LockHolder {
 public:
  LockHolder(const std::filesystem::path& path, int hold_us) {
    int ready[2];
    if (::pipe(ready) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      // The child touches nothing of the parent's SQLite state: its own connection.
      int rc = 0;
      try {
        Database db(path);
        Transaction tx(db);
        db.exec(
            "INSERT INTO events (t_s, wall_utc_s, level, kind, message) "
            "VALUES (0, 0, 'info', 'test', 'from the other process')");
        const char byte = 1;
        if (::write(ready[1], &byte, 1) != 1) rc = 3;
        ::usleep(static_cast<useconds_t>(hold_us));
        tx.commit();
      } catch (...) {
        rc = 2;
      }
      ::_exit(rc);
    }
    char byte = 0;
    locked_ = pid_ > 0 && ::read(ready[0], &byte, 1) == 1;
    ::close(ready[0]);
    ::close(ready[1]);
  }
  ~LockHolder() { exit_status(); }
  LockHolder(const LockHolder&) = delete;
  LockHolder& operator=(const LockHolder&) = delete;

  bool locked() const { return locked_; }
  /// The child's exit code (0: it held the lock and committed), -1 if none.
  int exit_status() {
    if (pid_ > 0) {
      int status = 0;
      if (::waitpid(pid_, &status, 0) == pid_ && WIFEXITED(status)) code_ = WEXITSTATUS(status);
      pid_ = -1;
    }
    return code_;
  }

 private:
  pid_t pid_ = -1;
  bool locked_ = false;
  int code_ = -1;
};

// Another process holds the write lock for a while: the writer's commits
// fail with "database is locked", are retried, and then all go in.
TEST(RecordWriter, ALockHeldByAnotherProcessDelaysButLosesNothing) {
  test::TempDir dir;
  const auto path = fresh_db(dir);
  LockHolder other(path, 1500000);
  ASSERT_TRUE(other.locked());
  {
    RecordWriter w(path, fast_params());
    for (int i = 0; i < 20; ++i) ASSERT_TRUE(w.offer(sample(i)));
    EXPECT_TRUE(eventually([&] { return !w.health().ok; }, 1400ms)) << "the lock was not seen";
    EXPECT_NE(w.stats().last_error.find("locked"), std::string::npos) << w.stats().last_error;
    ASSERT_TRUE(w.flush(10.0));
    EXPECT_TRUE(w.health().ok);
  }
  EXPECT_EQ(other.exit_status(), 0);
  EXPECT_EQ(count(path, "SELECT count(*) FROM gas_samples"), 20);
  EXPECT_EQ(count(path, "SELECT count(*) FROM events WHERE message = 'from the other process'"), 1);
}

// Only poses are being written when the lock comes: the writer keeps the
// last one as its probe and retries it, so the pose log resumes by itself
// once the lock is gone, without a science record to push it.
TEST(RecordWriter, APoseOnlyFaultRecoversWithoutScienceToRetry) {
  test::TempDir dir;
  const auto path = fresh_db(dir);
  LockHolder other(path, 800000);
  ASSERT_TRUE(other.locked());
  RecordWriter w(path, fast_params());
  for (int i = 0; i < 20 && w.health().ok; ++i) {
    w.offer(pose(i));
    std::this_thread::sleep_for(20ms);
  }
  ASSERT_TRUE(eventually([&] { return !w.health().ok; }, 2000ms)) << "the lock was not seen";
  EXPECT_FALSE(w.offer(pose(100)));  // paused
  EXPECT_TRUE(eventually([&] { return w.health().ok; }, 5000ms)) << w.health().error;
  EXPECT_TRUE(w.offer(pose(101)));  // resumed
  ASSERT_TRUE(w.flush());
  EXPECT_EQ(other.exit_status(), 0);
  EXPECT_GE(count(path, "SELECT count(*) FROM poses WHERE t_s = 101"), 1);
}

// A file without our schema: the writer thread reports the fault and keeps
// the process alive; stop() returns and counts what it could not write.
TEST(RecordWriter, ASchemaErrorOnTheThreadIsAFaultNotACrash) {
  test::TempDir dir;
  const auto path = dir.path() / "empty.db";
  { Database db(path); }
  RecordWriter w(path, fast_params());
  ASSERT_TRUE(w.offer(event("never written")));
  ASSERT_TRUE(eventually([&] { return !w.health().ok; }));
  EXPECT_NE(w.health().error.find("no such table"), std::string::npos) << w.health().error;
  EXPECT_FALSE(w.flush(0.2));
  const auto t0 = std::chrono::steady_clock::now();
  w.stop(0.2);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 3s);
  EXPECT_EQ(w.stats().of(RecordKind::kEvent).lost, 1u);
  EXPECT_EQ(w.stats().committed_seq, 1u);  // given up: counted, no longer pending
}

// Retention: poses older than pose_full_rate_s keep every 10th row, science
// records are untouched, and the freed pages go back to the disk.
TEST(RecordWriter, RetentionThinsOldPosesAndReturnsTheirPages) {
  test::TempDir dir;
  const auto path = fresh_db(dir);
  {
    WriterParams p;
    p.pose_capacity = 100000;
    p.pose_full_rate_s = 0;  // no retention while the old rows are written
    RecordWriter w(path, p);
    for (int i = 0; i < 20000; ++i) w.offer(pose(i));
    for (int i = 0; i < 100; ++i) w.offer(sample(i));
    ASSERT_TRUE(w.flush());
  }
  auto pages = [&] { return count(path, "PRAGMA page_count"); };
  const auto before = pages();
  auto p = fast_params();
  p.pose_full_rate_s = 0.01;
  p.maintenance_interval_s = 0.05;
  RecordWriter w(path, p);
  // The robot logs poses all the time, so the writer never sees an empty
  // batch: retention must run between busy ones too.
  std::atomic<bool> stop{false};
  std::thread logger([&] {
    for (int i = 0; !stop; ++i) {
      w.offer(pose(100000 + i));
      std::this_thread::sleep_for(1ms);
    }
  });
  const bool thinned = eventually([&] {
    return count(path, "SELECT count(*) FROM poses WHERE t_s < 20000") == 2000 &&
           w.stats().poses_thinned >= 18000;
  });
  stop = true;
  logger.join();
  ASSERT_TRUE(thinned) << w.stats().poses_thinned;
  EXPECT_EQ(count(path, "SELECT count(*) FROM poses WHERE t_s < 20000 AND id % 10 != 0"), 0);
  EXPECT_EQ(count(path, "SELECT count(*) FROM gas_samples"), 100);
  EXPECT_TRUE(eventually([&] { return pages() < before * 3 / 4; }))
      << before << " -> " << pages() << " pages";
}

TEST(RecordWriter, RejectsBadParamsAndPaths) {
  test::TempDir dir;
  WriterParams p;
  p.pose_capacity = 0;
  EXPECT_THROW(RecordWriter(fresh_db(dir), p), std::invalid_argument);
  p = {};
  p.flush_interval_s = 0.0;
  EXPECT_THROW(RecordWriter(fresh_db(dir), p), std::invalid_argument);
  p = {};
  p.retry_max_s = 0.1;
  p.retry_initial_s = 1.0;
  EXPECT_THROW(RecordWriter(fresh_db(dir), p), std::invalid_argument);
  EXPECT_THROW(RecordWriter("/nonexistent-dir/x.db", {}), DbError);
}

}  // namespace
}  // namespace we::db
