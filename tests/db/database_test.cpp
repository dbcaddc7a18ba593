#include "db/database.hpp"

#include <gtest/gtest.h>

#include "db/migrations.hpp"
#include "db/site_repository.hpp"
#include "tests/test_paths.hpp"

namespace we::db {
namespace {

std::int64_t count(Database& db, const std::string& sql) {
  auto st = db.prepare(sql);
  st.step();
  return st.column_int(0);
}

TEST(Migrations, FreshFileGetsTheWholeSchemaInWalMode) {
  test::TempDir dir;
  Database db(dir.path() / "a.db");
  EXPECT_EQ(db.user_version(), 0);
  EXPECT_EQ(migrate(db), latest_schema_version());
  EXPECT_EQ(db.user_version(), latest_schema_version());
  for (const char* table :
       {"sites", "rings", "no_go_zones", "missions", "schedules", "runs", "ring_visits", "poses",
        "gas_samples", "fluxes", "events", "users", "tokens"}) {
    EXPECT_EQ(
        count(db, std::string("SELECT count(*) FROM sqlite_master WHERE type='table' AND name='") +
                      table + "'"),
        1)
        << table;
  }
  auto mode = db.prepare("PRAGMA journal_mode");
  mode.step();
  EXPECT_EQ(mode.column_text(0), "wal");
  EXPECT_EQ(count(db, "PRAGMA foreign_keys"), 1);
  EXPECT_EQ(count(db, "PRAGMA synchronous"), 1);  // NORMAL
}

TEST(Migrations, ReopenKeepsDataAndDoesNothing) {
  test::TempDir dir;
  const auto path = dir.path() / "a.db";
  {
    Database db(path);
    migrate(db);
    db.exec(
        "INSERT INTO events (t_s, wall_utc_s, level, kind, message) VALUES (1, 2, 'info', 'k', "
        "'m')");
  }
  Database db(path);
  EXPECT_EQ(migrate(db), latest_schema_version());
  EXPECT_EQ(count(db, "SELECT count(*) FROM events"), 1);
}

TEST(Migrations, RefusesAFileFromANewerBuild) {
  test::TempDir dir;
  Database db(dir.path() / "a.db");
  db.exec("PRAGMA user_version = 999");
  EXPECT_THROW(migrate(db), DbError);
  EXPECT_EQ(db.user_version(), 999);
}

TEST(Schema, StrictTablesRejectWrongTypesAndBadEnums) {
  test::TempDir dir;
  Database db(dir.path() / "a.db");
  migrate(db);
  EXPECT_THROW(db.exec("INSERT INTO events (t_s, wall_utc_s, level, kind, message) VALUES ('x', 2, "
                       "'info', 'k', 'm')"),
               DbError);
  EXPECT_THROW(db.exec("INSERT INTO events (t_s, wall_utc_s, level, kind, message) VALUES (1, 2, "
                       "'loud', 'k', 'm')"),
               DbError);
  EXPECT_THROW(
      db.exec("INSERT INTO rings (site_id, name, x_m, y_m, collar_height_m, inner_diameter_m) "
              "VALUES (42, 'r', 0, 0, 0.05, 0.2)"),
      DbError);  // no site 42: foreign keys are on
}

TEST(Database, OpenFailureNamesThePath) {
  try {
    Database db("/nonexistent-dir/x.db");
    FAIL();
  } catch (const DbError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.db"), std::string::npos);
  }
}

site::Site demo_site() {
  site::Site s;
  s.name = "s1";
  s.datum = {56.0, 10.0, 5.0};
  s.rings = {{"A", {1.0, 2.0}, 0.05, 0.2, 0.0}, {"B", {3.0, 4.0}, 0.06, 0.25, 0.01}};
  s.no_go_zones = {{"pond", site::NoGoKind::kPond, {{0, 0}, {1, 0}, {1, 1}}}};
  s.demo_route = {{0, 0}, {1, 1}};
  s.start_pose = {0.5, 0.5, 1.0};
  return s;
}

TEST(SiteRepository, RoundTripsASite) {
  test::TempDir dir;
  Database db(dir.path() / "a.db");
  migrate(db);
  SiteRepository repo(db);
  repo.upsert(demo_site());
  const auto s = repo.load("s1");
  ASSERT_TRUE(s);
  ASSERT_EQ(s->rings.size(), 2u);
  EXPECT_EQ(s->rings[1].name, "B");
  EXPECT_DOUBLE_EQ(s->rings[1].p_map.y(), 4.0);
  EXPECT_DOUBLE_EQ(s->rings[1].inner_diameter_m, 0.25);
  ASSERT_EQ(s->no_go_zones.size(), 1u);
  EXPECT_EQ(s->no_go_zones[0].kind, site::NoGoKind::kPond);
  EXPECT_EQ(s->no_go_zones[0].polygon.size(), 3u);
  EXPECT_EQ(s->demo_route.size(), 2u);
  EXPECT_DOUBLE_EQ(s->start_pose.yaw, 1.0);
  EXPECT_FALSE(repo.load("unknown"));
}

TEST(SiteRepository, UpsertKeepsRingIdsAndRetiresInsteadOfDeleting) {
  test::TempDir dir;
  Database db(dir.path() / "a.db");
  migrate(db);
  SiteRepository repo(db);
  repo.upsert(demo_site());
  const auto id_a = count(db, "SELECT id FROM rings WHERE name = 'A'");
  // A visit refers to ring A; re-importing a site without A must keep both.
  db.exec("INSERT INTO runs (status) VALUES ('completed')");
  db.exec("INSERT INTO ring_visits (run_id, ring_id, started_utc, status) VALUES (1, " +
          std::to_string(id_a) + ", 'x', 'done')");
  auto s = demo_site();
  s.rings.erase(s.rings.begin());
  s.rings[0].p_map = {9.0, 9.0};
  repo.upsert(s);
  EXPECT_EQ(count(db, "SELECT count(*) FROM rings"), 2);
  EXPECT_EQ(count(db, "SELECT retired FROM rings WHERE name = 'A'"), 1);
  EXPECT_EQ(count(db, "SELECT count(*) FROM ring_visits"), 1);
  const auto loaded = repo.load("s1");
  ASSERT_EQ(loaded->rings.size(), 1u);
  EXPECT_DOUBLE_EQ(loaded->rings[0].p_map.x(), 9.0);
  repo.upsert(demo_site());
  EXPECT_EQ(count(db, "SELECT id FROM rings WHERE name = 'A'"), id_a);
  EXPECT_EQ(count(db, "SELECT count(*) FROM rings WHERE retired = 0"), 2);
}

}  // namespace
}  // namespace we::db
