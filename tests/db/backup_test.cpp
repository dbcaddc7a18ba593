#include "db/backup.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "db/database.hpp"
#include "db/migrations.hpp"
#include "db/record_writer.hpp"
#include "tests/db/scalar_query.hpp"
#include "tests/test_paths.hpp"

namespace we::db {
namespace {

using test_util::count;

// The copy is made while a writer commits every few milliseconds: it is one
// consistent snapshot that passes its integrity check and holds at least
// everything committed before it started.
TEST(Backup, AnOnlineCopyWhileTheWriterCommitsIsWholeAndConsistent) {
  test::TempDir dir;
  const auto path = dir.path() / "live.db";
  {
    Database db(path);
    migrate(db);
  }
  WriterParams p;
  p.flush_interval_s = 0.005;
  p.pose_capacity = 1000000;
  RecordWriter w(path, p);
  for (int i = 0; i < 100000; ++i) {
    runtime::PoseRecord r;
    r.t_s = i;
    w.offer(r);
  }
  ASSERT_TRUE(w.flush());
  std::atomic<bool> stop{false};
  std::thread producer([&] {
    for (int i = 0; !stop; ++i) {
      w.offer(runtime::EventRecord{{1.0, runtime::EventLevel::kInfo, "k", std::to_string(i)}});
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  });
  std::int64_t calls = 0;
  BackupSummary s;
  std::string error;
  try {
    s = backup_database(path, dir.path() / "copy.db", [&](std::int64_t, std::int64_t) { ++calls; });
  } catch (const std::exception& e) {
    error = e.what();
  }
  stop = true;
  producer.join();
  ASSERT_EQ(error, "");
  EXPECT_GT(s.pages, 100);
  EXPECT_GT(calls, 1);  // copied in steps, not one lock-holding gulp
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "copy.db.part"));
  Database copy(dir.path() / "copy.db");
  auto check = copy.prepare("PRAGMA integrity_check");
  check.step();
  EXPECT_EQ(check.column_text(0), "ok");
  EXPECT_EQ(copy.user_version(), latest_schema_version());
  EXPECT_EQ(count(copy, "SELECT count(*) FROM poses"), 100000);
  // The events in the copy are a prefix of what was written: no gaps.
  const auto n = count(copy, "SELECT count(*) FROM events");
  EXPECT_EQ(count(copy, "SELECT count(*) FROM events WHERE CAST(message AS INTEGER) < " +
                            std::to_string(n)),
            n);
}

TEST(Backup, RefusesWhatIsNotOurDatabase) {
  test::TempDir dir;
  EXPECT_THROW(backup_database(dir.path() / "missing.db", dir.path() / "c.db"), DbError);
  {
    Database db(dir.path() / "other.db");
    db.exec("CREATE TABLE t (x)");
  }
  EXPECT_THROW(backup_database(dir.path() / "other.db", dir.path() / "c.db"), DbError);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "c.db"));
}

}  // namespace
}  // namespace we::db
