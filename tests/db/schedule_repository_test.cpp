#include "db/schedule_repository.hpp"

#include <gtest/gtest.h>

#include "db/migrations.hpp"
#include "db/mission_repository.hpp"
#include "db/record_writer.hpp"
#include "db/site_repository.hpp"
#include "tests/db/history_fixture.hpp"
#include "tests/db/scalar_query.hpp"
#include "tests/test_paths.hpp"

namespace we::db {
namespace {

using test_util::count;

struct Store {
  Store() : db(dir.path() / "s.db") {
    migrate(db);
    site::Site s = fixtures::two_ring_site();
    s.time_zone = "Europe/Copenhagen";
    SiteRepository(db).upsert(s);
  }
  test::TempDir dir;
  Database db;
};

mission::MissionSpec mission_spec(const std::string& name) {
  mission::MissionSpec m;
  m.name = name;
  m.site = "bog";
  m.rings = {"B", "A"};
  m.closure_s = 240;
  m.dead_band_s = 15;
  m.retries_per_ring = 2;
  m.on_ring_failure = mission::RingFailurePolicy::kAbort;
  m.return_to_start = false;
  m.optimise_order = true;
  return m;
}

mission::UnixSeconds at(const std::string& text, const std::string& zone = "Europe/Copenhagen") {
  std::string why;
  const auto t = mission::parse_time(text, zone, &why);
  EXPECT_TRUE(t) << why;
  return t.value_or(0);
}

mission::ScheduleSpec nightly(std::int64_t mission_id) {
  mission::ScheduleSpec s;
  s.name = "nightly";
  s.mission_id = mission_id;
  s.kind = mission::ScheduleKind::kCron;
  s.cron = "30 2 * * *";
  s.window = mission::LocalWindow{22 * 60, 5 * 60};
  s.catch_up = mission::CatchUpPolicy::kRunOnce;
  s.late_grace_s = 120;
  return s;
}

TEST(MissionRepository, StoredMissionsRoundTripAndRefuseWhatWouldBreakThem) {
  Store st;
  MissionRepository missions(st.db);
  const auto a = missions.add(mission_spec("transect"));
  ASSERT_TRUE(a.ok()) << a.message;
  const auto row = missions.find(a.id);
  ASSERT_TRUE(row);
  EXPECT_EQ(row->spec.rings, (std::vector<std::string>{"B", "A"}));
  EXPECT_EQ(row->spec.closure_s, 240);
  EXPECT_EQ(row->spec.dead_band_s, 15);
  EXPECT_EQ(row->spec.retries_per_ring, 2);
  EXPECT_EQ(row->spec.on_ring_failure, mission::RingFailurePolicy::kAbort);
  EXPECT_FALSE(row->spec.return_to_start);
  EXPECT_TRUE(row->spec.optimise_order);
  EXPECT_EQ(row->spec.site, "bog");
  EXPECT_EQ(row->updated_utc, "");

  EXPECT_EQ(missions.add(mission_spec("transect")).status, StoreStatus::kNameTaken);
  auto elsewhere = mission_spec("x");
  elsewhere.site = "moor";
  EXPECT_EQ(missions.add(elsewhere).status, StoreStatus::kNotFound);
  auto bad = mission_spec("bad");
  bad.closure_s = -1;
  const auto refused = missions.add(bad);
  EXPECT_EQ(refused.status, StoreStatus::kInvalid);
  EXPECT_NE(refused.message.find("closure_s"), std::string::npos) << refused.message;
  auto nameless = mission_spec("");
  EXPECT_EQ(missions.add(nameless).status, StoreStatus::kInvalid);
  EXPECT_EQ(count(st.db, "SELECT count(*) FROM missions"), 1);

  auto changed = mission_spec("transect-2");
  changed.rings = {"A"};
  ASSERT_TRUE(missions.update(a.id, changed).ok());
  EXPECT_EQ(missions.find(a.id)->spec.rings, (std::vector<std::string>{"A"}));
  EXPECT_NE(missions.find(a.id)->updated_utc, "");
  EXPECT_EQ(missions.update(999, changed).status, StoreStatus::kNotFound);
  const auto b = missions.add(mission_spec("other"));
  EXPECT_EQ(missions.update(b.id, changed).status, StoreStatus::kNameTaken);
  EXPECT_EQ(missions.list("bog").size(), 2u);
  EXPECT_EQ(missions.list("moor").size(), 0u);

  // A mission with runs stays: its runs refer to it.
  st.db.exec("INSERT INTO runs (mission_id, status) VALUES (" + std::to_string(a.id) +
             ", 'completed')");
  EXPECT_EQ(missions.remove(a.id).status, StoreStatus::kInUse);
  EXPECT_TRUE(missions.find(a.id));
  EXPECT_TRUE(missions.remove(b.id).ok());
  EXPECT_EQ(missions.remove(b.id).status, StoreStatus::kNotFound);
}

TEST(ScheduleRepository, SchedulesRoundTripInTheirSitesZoneAndSurviveReopening) {
  Store st;
  const auto m = MissionRepository(st.db).add(mission_spec("transect"));
  ASSERT_TRUE(m.ok());
  std::int64_t id = 0;
  const auto created = at("2026-06-01T12:00");
  {
    ScheduleRepository repo(st.db);
    const auto r = repo.add(nightly(m.id), created);
    ASSERT_TRUE(r.ok()) << r.message;
    id = r.id;
    EXPECT_EQ(repo.add(nightly(m.id), created).status, StoreStatus::kNameTaken);
    auto orphan = nightly(999);
    orphan.name = "orphan";
    EXPECT_EQ(repo.add(orphan, created).status, StoreStatus::kNotFound);
    auto bad = nightly(m.id);
    bad.name = "bad";
    bad.cron = "30 25 * * *";
    const auto refused = repo.add(bad, created);
    EXPECT_EQ(refused.status, StoreStatus::kInvalid);
    EXPECT_NE(refused.message.find("hour"), std::string::npos) << refused.message;
  }
  // A new connection on the same file: what a restart sees.
  Database again(st.dir.path() / "s.db");
  ScheduleRepository repo(again);
  const auto row = repo.find(id);
  ASSERT_TRUE(row);
  EXPECT_EQ(row->spec.time_zone, "Europe/Copenhagen");  // the site's
  EXPECT_EQ(row->spec.cron, "30 2 * * *");
  ASSERT_TRUE(row->spec.window);
  EXPECT_EQ(row->spec.window->start_min, 22 * 60);
  EXPECT_EQ(row->spec.window->end_min, 5 * 60);
  EXPECT_EQ(row->spec.catch_up, mission::CatchUpPolicy::kRunOnce);
  EXPECT_EQ(row->spec.late_grace_s, 120);
  EXPECT_EQ(row->last_due_utc_s, created);
  EXPECT_EQ(row->mission_name, "transect");
  const mission::ScheduleRule rule(row->spec);
  EXPECT_EQ(mission::format_local(*rule.next_after(row->last_due_utc_s), row->spec.time_zone),
            "2026-06-02T02:30:00+02:00");

  // A firing moves last_due in the same transaction.
  FiringRow f;
  f.schedule_id = id;
  f.due_utc_s = at("2026-06-02T02:30");
  f.outcome = "requested";
  f.run_key = "schedule-1-x";
  const auto fid = repo.record_firing(f, f.due_utc_s);
  repo.set_firing_outcome(fid, "started", "");
  EXPECT_EQ(repo.find(id)->last_due_utc_s, f.due_utc_s);
  const auto fired = repo.firings(id);
  ASSERT_EQ(fired.size(), 1u);
  EXPECT_EQ(fired[0].outcome, "started");
  EXPECT_EQ(fired[0].run_key, "schedule-1-x");
  EXPECT_EQ(fired[0].due_utc_s, f.due_utc_s);
  EXPECT_FALSE(fired[0].decided_utc.empty());

  // Disabling keeps last_due; enabling restarts it (nothing owed from the pause).
  const auto later = at("2026-06-10T12:00");
  ASSERT_TRUE(repo.set_enabled(id, false, later).ok());
  EXPECT_EQ(repo.find(id)->last_due_utc_s, f.due_utc_s);
  ASSERT_TRUE(repo.set_enabled(id, true, later).ok());
  EXPECT_EQ(repo.find(id)->last_due_utc_s, later);

  // An interval rule replaces the cron one; its anchor is stored as an instant.
  auto every = nightly(row->spec.mission_id);
  every.kind = mission::ScheduleKind::kInterval;
  every.cron.clear();
  every.anchor_utc_s = at("2026-06-01T00:00");
  every.every_s = 6 * 3600;
  every.window.reset();
  ASSERT_TRUE(repo.update(id, every, later).ok());
  const auto updated = repo.find(id);
  EXPECT_EQ(updated->spec.kind, mission::ScheduleKind::kInterval);
  EXPECT_EQ(updated->spec.anchor_utc_s, every.anchor_utc_s);
  EXPECT_EQ(updated->spec.every_s, 6 * 3600);
  EXPECT_FALSE(updated->spec.window);
  EXPECT_EQ(repo.list().size(), 1u);

  // Removing the schedule takes its firings; runs it started keep their row.
  ASSERT_TRUE(repo.remove(id).ok());
  EXPECT_EQ(count(again, "SELECT count(*) FROM schedule_firings"), 0);
  EXPECT_EQ(repo.remove(id).status, StoreStatus::kNotFound);
}

TEST(ScheduleRepository, RunsStartedByAScheduleNameIt) {
  Store st;
  const auto m = MissionRepository(st.db).add(mission_spec("transect"));
  const auto s = ScheduleRepository(st.db).add(nightly(m.id), at("2026-06-01T12:00"));
  ASSERT_TRUE(s.ok());
  {
    RecordWriter writer(st.dir.path() / "s.db", WriterParams{});
    runtime::RunRecord run{"schedule-run", "bog", "transect", "running", "", false, s.id};
    writer.offer(run);
    ASSERT_TRUE(writer.flush());
  }
  EXPECT_EQ(count(st.db,
                  "SELECT count(*) FROM runs WHERE run_key = 'schedule-run' AND "
                  "schedule_id = " +
                      std::to_string(s.id) + " AND mission_id = " + std::to_string(m.id)),
            1);
}

}  // namespace
}  // namespace we::db
