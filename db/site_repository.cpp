#include "db/site_repository.hpp"

#include <nlohmann/json.hpp>

#include "robot/geometry/geodesy.hpp"

namespace we::db {

namespace {
// [[x, y], ...] in map metres.
std::string points_json(const std::vector<geometry::Vec2>& points) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& v : points) out.push_back({v.x(), v.y()});
  return out.dump();
}

std::vector<geometry::Vec2> points_from_json(const std::string& text) {
  std::vector<geometry::Vec2> out;
  for (const auto& v : nlohmann::json::parse(text))
    out.emplace_back(v.at(0).get<double>(), v.at(1).get<double>());
  return out;
}
}  // namespace

std::int64_t SiteRepository::upsert(const site::Site& s) {
  const geometry::LocalTangentPlane ltp(s.datum);
  Transaction tx(db_);
  auto up = db_.prepare(
      "INSERT INTO sites (name, datum_lat_deg, datum_lon_deg, datum_alt_m, start_x_m, start_y_m, "
      "start_yaw_rad, "
      "demo_route_json, time_zone) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9) "
      "ON CONFLICT (name) DO UPDATE SET datum_lat_deg = ?2, datum_lon_deg = ?3, datum_alt_m = ?4, "
      "start_x_m = ?5, start_y_m = ?6, start_yaw_rad = ?7, demo_route_json = ?8, time_zone = ?9, "
      "updated_utc = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') RETURNING id");
  up.bind(1, s.name).bind(2, s.datum.lat_deg).bind(3, s.datum.lon_deg).bind(4, s.datum.alt_m);
  up.bind(5, s.start_pose.x)
      .bind(6, s.start_pose.y)
      .bind(7, s.start_pose.yaw)
      .bind(8, points_json(s.demo_route))
      .bind(9, s.time_zone);
  up.step();
  const std::int64_t site_id = up.column_int(0);
  up.reset();

  // A ring taught in the field or edited through the API stays as it is
  // when the site file is loaded again (at every start): it is newer.
  db_.prepare(
         "UPDATE rings SET retired = 1 WHERE site_id = ?1 AND taught_utc IS NULL AND edited_utc IS "
         "NULL")
      .bind(1, site_id)
      .run();
  auto ring = db_.prepare(
      "INSERT INTO rings (site_id, name, x_m, y_m, lat_deg, lon_deg, collar_height_m, "
      "inner_diameter_m, tilt_rad) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9) "
      "ON CONFLICT (site_id, name) DO UPDATE SET x_m = ?3, y_m = ?4, lat_deg = ?5, lon_deg = ?6, "
      "collar_height_m = ?7, inner_diameter_m = ?8, tilt_rad = ?9, retired = 0 "
      "WHERE rings.taught_utc IS NULL AND rings.edited_utc IS NULL");
  for (const auto& r : s.rings) {
    const auto geo = ltp.to_wgs84(geometry::Vec3(r.p_map.x(), r.p_map.y(), 0.0));
    ring.bind(1, site_id).bind(2, r.name).bind(3, r.p_map.x()).bind(4, r.p_map.y());
    ring.bind(5, geo.lat_deg)
        .bind(6, geo.lon_deg)
        .bind(7, r.collar_height_m)
        .bind(8, r.inner_diameter_m);
    ring.bind(9, r.tilt_rad);
    ring.run();
  }

  auto edited = db_.prepare("SELECT zones_edited_utc IS NOT NULL FROM sites WHERE id = ?1");
  edited.bind(1, site_id);
  edited.step();
  if (edited.column_int(0) == 0) write_zones(site_id, s.no_go_zones);
  tx.commit();
  return site_id;
}

void SiteRepository::write_zones(std::int64_t site_id, const std::vector<site::NoGoZone>& zones) {
  db_.prepare("DELETE FROM no_go_zones WHERE site_id = ?1").bind(1, site_id).run();
  auto zone = db_.prepare(
      "INSERT INTO no_go_zones (site_id, name, kind, polygon_json) VALUES (?1, ?2, ?3, ?4)");
  for (const auto& z : zones) {
    zone.bind(1, site_id)
        .bind(2, z.name)
        .bind(3, site::to_string(z.kind))
        .bind(4, points_json(z.polygon));
    zone.run();
  }
}

std::vector<SiteSummary> SiteRepository::list() {
  auto st = db_.prepare(
      "SELECT s.id, s.name, s.datum_lat_deg, s.datum_lon_deg, s.datum_alt_m, s.time_zone, "
      "(SELECT count(*) FROM rings r WHERE r.site_id = s.id AND r.retired = 0), "
      "(SELECT count(*) FROM no_go_zones z WHERE z.site_id = s.id), s.updated_utc "
      "FROM sites s ORDER BY s.id");
  std::vector<SiteSummary> out;
  while (st.step()) {
    SiteSummary s;
    s.id = st.column_int(0);
    s.name = st.column_text(1);
    s.datum = {st.column_double(2), st.column_double(3), st.column_double(4)};
    s.time_zone = st.column_text(5);
    s.rings = static_cast<int>(st.column_int(6));
    s.zones = static_cast<int>(st.column_int(7));
    s.updated_utc = st.column_text(8);
    out.push_back(std::move(s));
  }
  return out;
}

std::optional<std::int64_t> SiteRepository::id_of(const std::string& name) {
  auto st = db_.prepare("SELECT id FROM sites WHERE name = ?1");
  st.bind(1, name);
  if (!st.step()) return std::nullopt;
  return st.column_int(0);
}

std::optional<std::string> SiteRepository::name_of(std::int64_t id) {
  auto st = db_.prepare("SELECT name FROM sites WHERE id = ?1");
  st.bind(1, id);
  if (!st.step()) return std::nullopt;
  return st.column_text(0);
}

std::optional<std::int64_t> SiteRepository::create(const std::string& name,
                                                   const geometry::Wgs84& datum,
                                                   const std::string& time_zone) {
  auto st = db_.prepare(
      "INSERT INTO sites (name, datum_lat_deg, datum_lon_deg, datum_alt_m, time_zone) "
      "VALUES (?1, ?2, ?3, ?4, ?5) ON CONFLICT (name) DO NOTHING RETURNING id");
  st.bind(1, name).bind(2, datum.lat_deg).bind(3, datum.lon_deg).bind(4, datum.alt_m);
  st.bind(5, time_zone);
  if (!st.step()) return std::nullopt;
  return st.column_int(0);
}

bool SiteRepository::update(std::int64_t id, const geometry::Wgs84& datum,
                            const std::string& time_zone) {
  auto st = db_.prepare(
      "UPDATE sites SET datum_lat_deg = ?2, datum_lon_deg = ?3, datum_alt_m = ?4, time_zone = ?5, "
      "updated_utc = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE id = ?1");
  st.bind(1, id).bind(2, datum.lat_deg).bind(3, datum.lon_deg).bind(4, datum.alt_m);
  st.bind(5, time_zone);
  st.run();
  return db_.changes() > 0;
}

SiteRepository::Dependents SiteRepository::dependents(std::int64_t id) {
  Dependents d;
  auto missions = db_.prepare("SELECT count(*) FROM missions WHERE site_id = ?1");
  missions.bind(1, id);
  missions.step();
  d.missions = missions.column_int(0);
  auto visits = db_.prepare(
      "SELECT count(*) FROM ring_visits v JOIN rings r ON r.id = v.ring_id WHERE r.site_id = ?1");
  visits.bind(1, id);
  visits.step();
  d.visits = visits.column_int(0);
  return d;
}

bool SiteRepository::remove(std::int64_t id) {
  db_.prepare("DELETE FROM sites WHERE id = ?1").bind(1, id).run();
  return db_.changes() > 0;
}

bool SiteRepository::put_ring(const std::string& site_name, const site::Ring& r) {
  auto site = db_.prepare(
      "SELECT id, datum_lat_deg, datum_lon_deg, datum_alt_m FROM sites WHERE name = ?1");
  site.bind(1, site_name);
  if (!site.step()) return false;
  const std::int64_t site_id = site.column_int(0);
  const geometry::LocalTangentPlane ltp(
      {site.column_double(1), site.column_double(2), site.column_double(3)});
  const auto geo = ltp.to_wgs84(geometry::Vec3(r.p_map.x(), r.p_map.y(), 0.0));
  std::optional<Transaction> tx;  // the caller's when it has one open
  if (!db_.in_transaction()) tx.emplace(db_);
  auto ring = db_.prepare(
      "INSERT INTO rings (site_id, name, x_m, y_m, lat_deg, lon_deg, collar_height_m, "
      "inner_diameter_m, tilt_rad, edited_utc) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, strftime('%Y-%m-%dT%H:%M:%fZ', 'now')) "
      "ON CONFLICT (site_id, name) DO UPDATE SET x_m = ?3, y_m = ?4, lat_deg = ?5, lon_deg = ?6, "
      "collar_height_m = ?7, inner_diameter_m = ?8, tilt_rad = ?9, retired = 0, "
      "edited_utc = excluded.edited_utc");
  ring.bind(1, site_id).bind(2, r.name).bind(3, r.p_map.x()).bind(4, r.p_map.y());
  ring.bind(5, geo.lat_deg).bind(6, geo.lon_deg).bind(7, r.collar_height_m);
  ring.bind(8, r.inner_diameter_m).bind(9, r.tilt_rad);
  ring.run();
  touch(site_id);
  if (tx) tx->commit();
  return true;
}

bool SiteRepository::retire_ring(const std::string& site_name, const std::string& ring_name) {
  const auto site_id = id_of(site_name);
  if (!site_id) return false;
  std::optional<Transaction> tx;  // the caller's when it has one open
  if (!db_.in_transaction()) tx.emplace(db_);
  db_.prepare(
         "UPDATE rings SET retired = 1, edited_utc = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') "
         "WHERE site_id = ?1 AND name = ?2 AND retired = 0")
      .bind(1, *site_id)
      .bind(2, ring_name)
      .run();
  const bool retired = db_.changes() > 0;
  if (retired) touch(*site_id);
  if (tx) tx->commit();
  return retired;
}

bool SiteRepository::replace_zones(const std::string& site_name,
                                   const std::vector<site::NoGoZone>& zones) {
  const auto site_id = id_of(site_name);
  if (!site_id) return false;
  std::optional<Transaction> tx;  // the caller's when it has one open
  if (!db_.in_transaction()) tx.emplace(db_);
  write_zones(*site_id, zones);
  db_.prepare(
         "UPDATE sites SET zones_edited_utc = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE id = ?1")
      .bind(1, *site_id)
      .run();
  touch(*site_id);
  if (tx) tx->commit();
  return true;
}

void SiteRepository::touch(std::int64_t site_id) {
  db_.prepare("UPDATE sites SET updated_utc = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE id = ?1")
      .bind(1, site_id)
      .run();
}

std::optional<site::Site> SiteRepository::load(const std::string& name) {
  auto st = db_.prepare(
      "SELECT id, datum_lat_deg, datum_lon_deg, datum_alt_m, start_x_m, start_y_m, start_yaw_rad, "
      "demo_route_json, time_zone "
      "FROM sites "
      "WHERE name = ?1");
  st.bind(1, name);
  if (!st.step()) return std::nullopt;
  site::Site s;
  s.name = name;
  const std::int64_t id = st.column_int(0);
  s.datum = {st.column_double(1), st.column_double(2), st.column_double(3)};
  s.start_pose = {st.column_double(4), st.column_double(5), st.column_double(6)};
  s.demo_route = points_from_json(st.column_text(7));
  s.time_zone = st.column_text(8);

  auto rings = db_.prepare(
      "SELECT name, x_m, y_m, collar_height_m, inner_diameter_m, tilt_rad FROM rings "
      "WHERE site_id = ?1 AND retired = 0 ORDER BY id");
  rings.bind(1, id);
  while (rings.step()) {
    site::Ring r;
    r.name = rings.column_text(0);
    r.p_map = geometry::Vec2(rings.column_double(1), rings.column_double(2));
    r.collar_height_m = rings.column_double(3);
    r.inner_diameter_m = rings.column_double(4);
    r.tilt_rad = rings.column_double(5);
    s.rings.push_back(r);
  }
  auto zones = db_.prepare(
      "SELECT name, kind, polygon_json FROM no_go_zones WHERE site_id = ?1 ORDER BY id");
  zones.bind(1, id);
  while (zones.step()) {
    site::NoGoZone z;
    z.name = zones.column_text(0);
    z.kind = site::no_go_kind_from_string(zones.column_text(1)).value_or(site::NoGoKind::kOther);
    z.polygon = points_from_json(zones.column_text(2));
    s.no_go_zones.push_back(z);
  }
  return s;
}

}  // namespace we::db
