#include "db/migrations.hpp"

#include <array>
#include <stdexcept>
#include <string>

namespace we::db {

namespace {

// Each entry moves the schema from version i to i + 1. Never edit a released
// entry: add a new one. Tables are STRICT so a wrong type is an error, not a
// silent conversion. Times: *_utc are ISO-8601 text, t_s is the robot loop
// clock [s], wall_utc_s is Unix time [s].
constexpr std::array<const char*, 7> kMigrations = {
    R"sql(
CREATE TABLE sites (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  datum_lat_deg REAL NOT NULL,
  datum_lon_deg REAL NOT NULL,
  datum_alt_m REAL NOT NULL,
  start_x_m REAL NOT NULL DEFAULT 0,
  start_y_m REAL NOT NULL DEFAULT 0,
  start_yaw_rad REAL NOT NULL DEFAULT 0,
  demo_route_json TEXT NOT NULL DEFAULT '[]' CHECK (json_valid(demo_route_json)),
  created_utc TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  updated_utc TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
) STRICT;

CREATE TABLE rings (
  id INTEGER PRIMARY KEY,
  site_id INTEGER NOT NULL REFERENCES sites(id) ON DELETE CASCADE,
  name TEXT NOT NULL,
  x_m REAL NOT NULL,
  y_m REAL NOT NULL,
  lat_deg REAL,
  lon_deg REAL,
  collar_height_m REAL NOT NULL,
  inner_diameter_m REAL NOT NULL,
  tilt_rad REAL NOT NULL DEFAULT 0,
  retired INTEGER NOT NULL DEFAULT 0 CHECK (retired IN (0, 1)),
  UNIQUE (site_id, name)
) STRICT;

CREATE TABLE no_go_zones (
  id INTEGER PRIMARY KEY,
  site_id INTEGER NOT NULL REFERENCES sites(id) ON DELETE CASCADE,
  name TEXT NOT NULL,
  kind TEXT NOT NULL CHECK (kind IN ('vegetation', 'pond', 'collar', 'boundary', 'other')),
  polygon_json TEXT NOT NULL CHECK (json_valid(polygon_json))
) STRICT;

CREATE TABLE missions (
  id INTEGER PRIMARY KEY,
  site_id INTEGER NOT NULL REFERENCES sites(id),
  name TEXT NOT NULL,
  ring_order_json TEXT NOT NULL CHECK (json_valid(ring_order_json)),
  closure_s REAL NOT NULL DEFAULT 300 CHECK (closure_s > 0),
  dead_band_s REAL NOT NULL DEFAULT 20 CHECK (dead_band_s >= 0),
  created_utc TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  UNIQUE (site_id, name)
) STRICT;

CREATE TABLE schedules (
  id INTEGER PRIMARY KEY,
  mission_id INTEGER NOT NULL REFERENCES missions(id) ON DELETE CASCADE,
  start_utc TEXT NOT NULL,
  end_utc TEXT,
  repeat_unit TEXT NOT NULL DEFAULT 'never'
    CHECK (repeat_unit IN ('never', 'minutely', 'hourly', 'daily', 'weekly')),
  repeat_every INTEGER NOT NULL DEFAULT 1 CHECK (repeat_every >= 1),
  enabled INTEGER NOT NULL DEFAULT 1 CHECK (enabled IN (0, 1))
) STRICT;

CREATE TABLE runs (
  id INTEGER PRIMARY KEY,
  mission_id INTEGER REFERENCES missions(id),
  schedule_id INTEGER REFERENCES schedules(id) ON DELETE SET NULL,
  started_utc TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  ended_utc TEXT,
  status TEXT NOT NULL CHECK (status IN ('running', 'completed', 'aborted', 'failed')),
  message TEXT
) STRICT;

CREATE TABLE ring_visits (
  id INTEGER PRIMARY KEY,
  run_id INTEGER NOT NULL REFERENCES runs(id),
  ring_id INTEGER NOT NULL REFERENCES rings(id),
  started_utc TEXT NOT NULL,
  ended_utc TEXT,
  status TEXT NOT NULL CHECK (status IN ('navigating', 'aligning', 'sampling', 'done', 'skipped', 'failed')),
  tcp_error_m REAL,
  sealed INTEGER CHECK (sealed IN (0, 1)),
  message TEXT
) STRICT;

CREATE TABLE poses (
  id INTEGER PRIMARY KEY,
  run_id INTEGER REFERENCES runs(id),
  t_s REAL NOT NULL,
  wall_utc_s REAL NOT NULL,
  x_m REAL NOT NULL,
  y_m REAL NOT NULL,
  z_m REAL NOT NULL,
  roll_rad REAL NOT NULL,
  pitch_rad REAL NOT NULL,
  yaw_rad REAL NOT NULL,
  vx_mps REAL NOT NULL,
  wz_rps REAL NOT NULL,
  source TEXT NOT NULL
) STRICT;
CREATE INDEX poses_by_time ON poses (wall_utc_s);

CREATE TABLE gas_samples (
  id INTEGER PRIMARY KEY,
  visit_id INTEGER REFERENCES ring_visits(id),
  analyzer TEXT NOT NULL,
  t_s REAL NOT NULL,
  wall_utc_s REAL NOT NULL,
  co2_ppm REAL,
  ch4_ppb REAL,
  n2o_ppb REAL,
  h2o_ppm REAL,
  cell_temperature_k REAL,
  cell_pressure_pa REAL,
  diag INTEGER
) STRICT;
CREATE INDEX gas_samples_by_visit ON gas_samples (visit_id, t_s);

CREATE TABLE fluxes (
  id INTEGER PRIMARY KEY,
  visit_id INTEGER NOT NULL REFERENCES ring_visits(id),
  gas TEXT NOT NULL CHECK (gas IN ('co2', 'ch4', 'n2o')),
  model TEXT NOT NULL CHECK (model IN ('lm', 'hm')),
  flux REAL,
  flux_units TEXT NOT NULL,
  r2 REAL,
  rmse REAL,
  p_value REAL,
  mdf REAL,
  g_factor REAL,
  kappa_max REAL,
  n_obs INTEGER,
  best INTEGER NOT NULL DEFAULT 0 CHECK (best IN (0, 1)),
  flags TEXT NOT NULL DEFAULT ''
) STRICT;

CREATE TABLE events (
  id INTEGER PRIMARY KEY,
  t_s REAL NOT NULL,
  wall_utc_s REAL NOT NULL,
  level TEXT NOT NULL CHECK (level IN ('info', 'warning', 'error')),
  kind TEXT NOT NULL,
  message TEXT NOT NULL
) STRICT;

CREATE TABLE users (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  password_hash TEXT NOT NULL,
  role TEXT NOT NULL CHECK (role IN ('viewer', 'operator', 'admin')),
  created_utc TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
) STRICT;

CREATE TABLE tokens (
  id INTEGER PRIMARY KEY,
  user_id INTEGER NOT NULL REFERENCES users(id) ON DELETE CASCADE,
  token_hash TEXT NOT NULL UNIQUE,
  created_utc TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  expires_utc TEXT NOT NULL,
  revoked INTEGER NOT NULL DEFAULT 0 CHECK (revoked IN (0, 1))
) STRICT;
)sql",
    // 2: keys the robot loop gives runs and visits, so that samples and
    // fluxes written later in the same batch can refer to their visit.
    R"sql(
ALTER TABLE runs ADD COLUMN run_key TEXT;
CREATE UNIQUE INDEX runs_by_key ON runs (run_key);
ALTER TABLE ring_visits ADD COLUMN visit_key TEXT;
CREATE UNIQUE INDEX ring_visits_by_key ON ring_visits (visit_key);
CREATE INDEX fluxes_by_visit ON fluxes (visit_id);
)sql",
    // 3: what a flux table and a goFlux import need beside the fluxes: the
    // chamber the visit used (area, volume, and the pressure and temperature
    // its fluxes were computed with), each model's standard error and AICc and the
    // fitted window; indices for the queries by run and by time.
    R"sql(
ALTER TABLE ring_visits ADD COLUMN chamber_area_m2 REAL CHECK (chamber_area_m2 > 0);
ALTER TABLE ring_visits ADD COLUMN chamber_volume_m3 REAL CHECK (chamber_volume_m3 > 0);
ALTER TABLE ring_visits ADD COLUMN chamber_pressure_pa REAL CHECK (chamber_pressure_pa > 0);
ALTER TABLE ring_visits ADD COLUMN chamber_temperature_k REAL CHECK (chamber_temperature_k > 0);
ALTER TABLE fluxes ADD COLUMN se REAL;
ALTER TABLE fluxes ADD COLUMN aicc REAL;
ALTER TABLE fluxes ADD COLUMN window_start_s REAL;
ALTER TABLE fluxes ADD COLUMN window_end_s REAL;
CREATE INDEX ring_visits_by_run ON ring_visits (run_id);
CREATE INDEX ring_visits_by_ring ON ring_visits (ring_id, id);
CREATE INDEX gas_samples_by_time ON gas_samples (wall_utc_s);
)sql",
    // 4: missions as the executive runs them (retries, what a failed ring
    // does, the return), runs that name their site and mission, visits that
    // say how their ring was reached, and rings taught in the field with the
    // fix and sigma they were taught on.
    R"sql(
ALTER TABLE missions ADD COLUMN retries_per_ring INTEGER NOT NULL DEFAULT 1
  CHECK (retries_per_ring BETWEEN 0 AND 10);
ALTER TABLE missions ADD COLUMN on_ring_failure TEXT NOT NULL DEFAULT 'skip'
  CHECK (on_ring_failure IN ('skip', 'abort'));
ALTER TABLE missions ADD COLUMN return_to_start INTEGER NOT NULL DEFAULT 1
  CHECK (return_to_start IN (0, 1));
ALTER TABLE runs ADD COLUMN site TEXT;
ALTER TABLE runs ADD COLUMN mission_name TEXT;
ALTER TABLE ring_visits ADD COLUMN attempt INTEGER CHECK (attempt >= 1);
ALTER TABLE ring_visits ADD COLUMN targeting TEXT
  CHECK (targeting IN ('none', 'registered', 'centroid_fallback', 'taught_position'));
ALTER TABLE ring_visits ADD COLUMN staging_time_s REAL CHECK (staging_time_s >= 0);
ALTER TABLE rings ADD COLUMN taught_utc TEXT;
ALTER TABLE rings ADD COLUMN taught_carr_soln INTEGER CHECK (taught_carr_soln IN (0, 1, 2));
ALTER TABLE rings ADD COLUMN taught_sigma_m REAL CHECK (taught_sigma_m >= 0);
)sql",
    // 5: the scheduler. Sites say their time zone; stored missions say when
    // they were changed and whether their ring order is optimised. The first schedules table was
    // never written by any build (its repeat units could not say "night only" or follow a local
    // clock), so it is replaced by one the scheduler runs from: an interval
    // from an anchor or a cron rule in the site's zone, a local window, a
    // catch-up policy, and the last occurrence dealt with (what makes a
    // restart neither repeat nor forget a run). Every occurrence's outcome
    // is a schedule_firings row.
    R"sql(
ALTER TABLE sites ADD COLUMN time_zone TEXT NOT NULL DEFAULT 'UTC';
ALTER TABLE missions ADD COLUMN updated_utc TEXT;
ALTER TABLE missions ADD COLUMN optimise_order INTEGER NOT NULL DEFAULT 0
  CHECK (optimise_order IN (0, 1));
DROP TABLE schedules;
CREATE TABLE schedules (
  id INTEGER PRIMARY KEY,
  name TEXT NOT NULL UNIQUE,
  mission_id INTEGER NOT NULL REFERENCES missions(id) ON DELETE CASCADE,
  kind TEXT NOT NULL CHECK (kind IN ('interval', 'cron')),
  anchor_utc TEXT,
  every_s INTEGER CHECK (every_s BETWEEN 60 AND 31622400),
  cron TEXT,
  window_start TEXT,
  window_end TEXT,
  catch_up TEXT NOT NULL DEFAULT 'skip' CHECK (catch_up IN ('skip', 'run_once')),
  late_grace_s REAL NOT NULL DEFAULT 300 CHECK (late_grace_s >= 0),
  end_utc TEXT,
  enabled INTEGER NOT NULL DEFAULT 1 CHECK (enabled IN (0, 1)),
  last_due_utc TEXT NOT NULL,
  created_utc TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  updated_utc TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  CHECK ((kind = 'interval' AND anchor_utc IS NOT NULL AND every_s IS NOT NULL)
         OR (kind = 'cron' AND cron IS NOT NULL)),
  CHECK ((window_start IS NULL) = (window_end IS NULL))
) STRICT;
CREATE TABLE schedule_firings (
  id INTEGER PRIMARY KEY,
  schedule_id INTEGER NOT NULL REFERENCES schedules(id) ON DELETE CASCADE,
  due_utc TEXT NOT NULL,
  decided_utc TEXT NOT NULL,
  outcome TEXT NOT NULL
    CHECK (outcome IN ('requested', 'started', 'skipped_active', 'skipped_missed', 'refused')),
  missed INTEGER NOT NULL DEFAULT 0 CHECK (missed >= 0),
  run_key TEXT,
  message TEXT NOT NULL DEFAULT ''
) STRICT;
CREATE INDEX schedule_firings_by_schedule ON schedule_firings (schedule_id, id);
)sql",
    // 6: logins. A token is a browser's session (from a login, sent as a
    // cookie) or a script's (made by `wetexplorer token create` or the API,
    // sent as a Bearer header); it says which, carries a label for people,
    // and when it was last used.
    R"sql(
ALTER TABLE tokens ADD COLUMN kind TEXT NOT NULL DEFAULT 'script'
  CHECK (kind IN ('session', 'script'));
ALTER TABLE tokens ADD COLUMN label TEXT NOT NULL DEFAULT '';
ALTER TABLE tokens ADD COLUMN last_used_utc TEXT;
CREATE INDEX tokens_by_user ON tokens (user_id);
)sql",
    // 7: sites edited through the API. A ring put or retired there, and a
    // site's no-go zones replaced there, are newer than the site file, which
    // is loaded again at every start: the file no longer overwrites them.
    R"sql(
ALTER TABLE rings ADD COLUMN edited_utc TEXT;
ALTER TABLE sites ADD COLUMN zones_edited_utc TEXT;
)sql",
};

}  // namespace

int latest_schema_version() { return static_cast<int>(kMigrations.size()); }

int migrate(Database& db) { return migrate_to(db, latest_schema_version()); }

int migrate_to(Database& db, int target) {
  if (target < 0 || target > latest_schema_version()) {
    throw std::invalid_argument("migrate_to: no schema version " + std::to_string(target) +
                                " (this build knows 0 to " +
                                std::to_string(latest_schema_version()) + ")");
  }
  int version = db.user_version();
  if (version == 0) {
    // A new file: freed pages go back to the disk by incremental vacuum
    // (retention). The connection already wrote the WAL header, so the
    // setting takes effect through a VACUUM (instant on an empty file).
    auto tables = db.prepare("SELECT count(*) FROM sqlite_schema");
    tables.step();
    const bool empty = tables.column_int(0) == 0;
    tables.reset();
    if (empty) db.exec("PRAGMA auto_vacuum = INCREMENTAL; VACUUM");
  }
  if (version > latest_schema_version()) {
    throw DbError(db.path().string() + ": schema version " + std::to_string(version) +
                  " is newer than this build knows (" + std::to_string(latest_schema_version()) +
                  "); refusing to touch it");
  }
  for (; version < target; ++version) {
    Transaction tx(db);
    db.exec(kMigrations[static_cast<std::size_t>(version)]);
    db.exec("PRAGMA user_version = " + std::to_string(version + 1));
    tx.commit();
  }
  return version;
}

void require_current_schema(Database& db) {
  const int version = db.user_version();
  auto tables = db.prepare(
      "SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name IN ('sites', 'rings', "
      "'runs', 'ring_visits', 'gas_samples', 'fluxes', 'events', 'poses')");
  tables.step();
  if (version == 0 || tables.column_int(0) != 8) {
    throw DbError(db.path().string() + ": not a WetExplorer database (schema version " +
                  std::to_string(version) + ", " + std::to_string(tables.column_int(0)) +
                  " of its 8 record tables)");
  }
  if (version != latest_schema_version()) {
    throw DbError(db.path().string() + ": schema version " + std::to_string(version) +
                  ", this build reads " + std::to_string(latest_schema_version()) +
                  (version < latest_schema_version()
                       ? " (start the server on it once, or run `wetexplorer db migrate`, to "
                         "upgrade it in place)"
                       : " (written by a newer build)"));
  }
}

}  // namespace we::db
