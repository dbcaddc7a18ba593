#include "db/database.hpp"

#include <gtest/gtest.h>

#include "db/migrations.hpp"
#include "db/site_repository.hpp"
#include "tests/db/scalar_query.hpp"
#include "tests/test_paths.hpp"

namespace we::db {
namespace {

using test_util::count;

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
  EXPECT_EQ(count(db, "PRAGMA auto_vacuum"), 2);  // INCREMENTAL: retention returns pages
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

// A file of every earlier schema version, holding a closure as that version
// stored it, upgrades in place: nothing lost, the file intact, and what the
// newer versions added is there and writable.
TEST(Migrations, AFileOfEveryEarlierVersionUpgradesInPlace) {
  for (int from = 1; from < latest_schema_version(); ++from) {
    SCOPED_TRACE("from schema version " + std::to_string(from));
    test::TempDir dir;
    const auto path = dir.path() / "old.db";
    {
      Database db(path);
      ASSERT_EQ(migrate_to(db, from), from);
      ASSERT_EQ(db.user_version(), from);
      db.exec(R"sql(
INSERT INTO sites (id, name, datum_lat_deg, datum_lon_deg, datum_alt_m) VALUES (1, 'old', 56, 10, 5);
INSERT INTO rings (id, site_id, name, x_m, y_m, collar_height_m, inner_diameter_m)
  VALUES (1, 1, 'R1', 1, 2, 0.05, 0.2);
INSERT INTO runs (id, status) VALUES (1, 'completed');
INSERT INTO ring_visits (id, run_id, ring_id, started_utc, status) VALUES (1, 1, 1, '2026-01-01T00:00:00Z', 'done');
INSERT INTO gas_samples (visit_id, analyzer, t_s, wall_utc_s, co2_ppm) VALUES (1, 'LI-7810', 0, 1e9, 420);
INSERT INTO fluxes (visit_id, gas, model, flux, flux_units, best) VALUES (1, 'co2', 'lm', 1.5, 'umol m-2 s-1', 1);
INSERT INTO events (t_s, wall_utc_s, level, kind, message) VALUES (0, 1e9, 'info', 'k', 'old event');
)sql");
    }
    Database db(path);
    EXPECT_THROW(require_current_schema(db), DbError);  // readers ask for an upgrade
    EXPECT_EQ(migrate(db), latest_schema_version());
    EXPECT_NO_THROW(require_current_schema(db));
    auto ok = db.prepare("PRAGMA integrity_check");
    ASSERT_TRUE(ok.step());
    EXPECT_EQ(ok.column_text(0), "ok");
    EXPECT_EQ(count(db, "SELECT count(*) FROM gas_samples WHERE co2_ppm = 420 AND visit_id = 1"),
              1);
    EXPECT_EQ(count(db, "SELECT count(*) FROM fluxes WHERE flux = 1.5 AND best = 1"), 1);
    EXPECT_EQ(count(db, "SELECT count(*) FROM events WHERE message = 'old event'"), 1);
    db.exec("UPDATE runs SET run_key = 'k1' WHERE id = 1");
    db.exec("UPDATE ring_visits SET chamber_area_m2 = 0.0318, visit_key = 'k1-R1' WHERE id = 1");
    db.exec("UPDATE fluxes SET se = 0.01, aicc = -3, window_start_s = 20, window_end_s = 300");
    EXPECT_EQ(count(db, "SELECT count(*) FROM fluxes WHERE se = 0.01"), 1);
  }
}

TEST(Migrations, ReadersRefuseAFileThatIsNotOurs) {
  test::TempDir dir;
  {
    Database db(dir.path() / "other.db");
    db.exec("CREATE TABLE t (x); PRAGMA user_version = 3");
  }
  Database db(dir.path() / "other.db");
  try {
    require_current_schema(db);
    FAIL() << "accepted a foreign file";
  } catch (const DbError& e) {
    EXPECT_NE(std::string(e.what()).find("not a WetExplorer database"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(migrate_to(db, latest_schema_version() + 1), std::invalid_argument);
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

// The site file is loaded again at every start; what the API wrote since
// is newer and must survive it (before, a ring added through the API was
// retired, a retired one came back and edited zones were replaced).
TEST(SiteRepository, EditsThroughTheApiOutliveTheNextLoadOfTheFile) {
  test::TempDir dir;
  Database db(dir.path() / "a.db");
  migrate(db);
  SiteRepository repo(db);
  repo.upsert(demo_site());
  site::Ring added{"C", {7.0, 8.0}, 0.04, 0.3, 0.0};
  ASSERT_TRUE(repo.put_ring("s1", added));
  site::Ring moved = demo_site().rings[1];
  moved.p_map = {5.0, 6.0};
  ASSERT_TRUE(repo.put_ring("s1", moved));
  ASSERT_TRUE(repo.retire_ring("s1", "A"));
  EXPECT_FALSE(repo.retire_ring("s1", "A"));  // already retired
  ASSERT_TRUE(repo.replace_zones(
      "s1", {{"reeds", site::NoGoKind::kVegetation, {{2, 2}, {3, 2}, {3, 3}, {2, 3}}}}));
  EXPECT_FALSE(repo.put_ring("nowhere", added));

  repo.upsert(demo_site());  // the next start
  const auto s = repo.load("s1");
  ASSERT_TRUE(s);
  ASSERT_EQ(s->rings.size(), 2u);
  EXPECT_EQ(s->find_ring("A"), nullptr);
  ASSERT_NE(s->find_ring("C"), nullptr);
  EXPECT_DOUBLE_EQ(s->find_ring("C")->inner_diameter_m, 0.3);
  ASSERT_NE(s->find_ring("B"), nullptr);
  EXPECT_DOUBLE_EQ(s->find_ring("B")->p_map.x(), 5.0);
  ASSERT_EQ(s->no_go_zones.size(), 1u);
  EXPECT_EQ(s->no_go_zones[0].name, "reeds");
  EXPECT_EQ(s->no_go_zones[0].polygon.size(), 4u);
  // The ring's WGS-84 position follows its map position through the datum.
  EXPECT_NEAR(
      static_cast<double>(count(db, "SELECT round(lat_deg * 1e7) FROM rings WHERE name = 'C'")),
      56.0 * 1e7 + 8.0 / 111400.0 * 1e7, 2.0);
}

TEST(SiteRepository, ASiteIsCreatedUpdatedListedAndRemovedWithItsRings) {
  test::TempDir dir;
  Database db(dir.path() / "a.db");
  migrate(db);
  SiteRepository repo(db);
  const auto id = repo.create("fen", {55.5, 12.5, 3.0}, "Europe/Copenhagen");
  ASSERT_TRUE(id);
  EXPECT_FALSE(repo.create("fen", {0, 0, 0}, "UTC"));
  EXPECT_EQ(repo.id_of("fen"), id);
  EXPECT_EQ(repo.name_of(*id), "fen");
  ASSERT_TRUE(repo.put_ring("fen", {"A", {1.0, 1.0}, 0.05, 0.2, 0.0}));
  ASSERT_TRUE(repo.update(*id, {55.6, 12.6, 4.0}, "UTC"));
  const auto list = repo.list();
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0].rings, 1);
  EXPECT_DOUBLE_EQ(list[0].datum.lat_deg, 55.6);
  EXPECT_EQ(list[0].time_zone, "UTC");
  EXPECT_EQ(repo.dependents(*id).visits, 0);
  db.exec("INSERT INTO runs (status) VALUES ('completed')");
  db.exec(
      "INSERT INTO ring_visits (run_id, ring_id, started_utc, status) VALUES (1, (SELECT id "
      "FROM rings WHERE name = 'A'), 'x', 'done')");
  EXPECT_EQ(repo.dependents(*id).visits, 1);
  db.exec("DELETE FROM ring_visits");
  ASSERT_TRUE(repo.remove(*id));
  EXPECT_FALSE(repo.remove(*id));
  EXPECT_EQ(count(db, "SELECT count(*) FROM rings"), 0);
}

}  // namespace
}  // namespace we::db
