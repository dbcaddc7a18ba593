#include "db/mission_repository.hpp"

#include <nlohmann/json.hpp>

namespace we::db {

const char* to_string(StoreStatus s) {
  switch (s) {
    case StoreStatus::kOk:
      return "ok";
    case StoreStatus::kNotFound:
      return "not_found";
    case StoreStatus::kNameTaken:
      return "name_taken";
    case StoreStatus::kInUse:
      return "in_use";
    case StoreStatus::kInvalid:
      return "invalid";
  }
  return "unknown";
}

namespace {

constexpr const char* kColumns =
    "m.id, s.name, m.name, m.ring_order_json, m.closure_s, m.dead_band_s, m.retries_per_ring, "
    "m.on_ring_failure, m.return_to_start, m.created_utc, coalesce(m.updated_utc, ''), "
    "m.optimise_order";

MissionRow read_row(Statement& st) {
  MissionRow r;
  r.id = st.column_int(0);
  r.spec.site = st.column_text(1);
  r.spec.name = st.column_text(2);
  for (const auto& ring : nlohmann::json::parse(st.column_text(3)))
    r.spec.rings.push_back(ring.get<std::string>());
  r.spec.closure_s = st.column_double(4);
  r.spec.dead_band_s = st.column_double(5);
  r.spec.retries_per_ring = static_cast<int>(st.column_int(6));
  r.spec.on_ring_failure = st.column_text(7) == "abort" ? mission::RingFailurePolicy::kAbort
                                                        : mission::RingFailurePolicy::kSkip;
  r.spec.return_to_start = st.column_int(8) != 0;
  r.created_utc = st.column_text(9);
  r.updated_utc = st.column_text(10);
  r.spec.optimise_order = st.column_int(11) != 0;
  return r;
}

// ?2..?9 of the insert and the update.
void bind_fields(Statement& st, const mission::MissionSpec& spec) {
  st.bind(2, spec.name).bind(3, nlohmann::json(spec.rings).dump()).bind(4, spec.closure_s);
  st.bind(5, spec.dead_band_s).bind(6, spec.retries_per_ring);
  st.bind(7, mission::to_string(spec.on_ring_failure)).bind(8, spec.return_to_start ? 1 : 0);
  st.bind(9, spec.optimise_order ? 1 : 0);
}

// A stored mission needs a name (schedules and runs refer to it by it).
std::optional<StoreResult> invalid(const mission::MissionSpec& spec) {
  auto errors = spec.validate();
  if (spec.name.empty() || spec.name.size() > 64)
    errors.insert(errors.begin(), "name: a stored mission needs a name of 1 to 64 characters");
  if (errors.empty()) return std::nullopt;
  return StoreResult{StoreStatus::kInvalid, 0, errors.front()};
}

}  // namespace

StoreResult MissionRepository::add(const mission::MissionSpec& spec) {
  if (auto bad = invalid(spec)) return *bad;
  Transaction tx(db_);
  auto site = db_.prepare("SELECT id FROM sites WHERE name = ?1");
  site.bind(1, spec.site);
  if (!site.step()) return {StoreStatus::kNotFound, 0, "no site named '" + spec.site + "'"};
  const std::int64_t site_id = site.column_int(0);
  site.reset();
  auto taken = db_.prepare("SELECT id FROM missions WHERE site_id = ?1 AND name = ?2");
  taken.bind(1, site_id).bind(2, spec.name);
  if (taken.step())
    return {StoreStatus::kNameTaken, taken.column_int(0),
            "site '" + spec.site + "' already has a mission named '" + spec.name + "'"};
  taken.reset();
  auto ins = db_.prepare(
      "INSERT INTO missions (site_id, name, ring_order_json, closure_s, dead_band_s, "
      "retries_per_ring, on_ring_failure, return_to_start, optimise_order) "
      "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9)");
  ins.bind(1, site_id);
  bind_fields(ins, spec);
  ins.run();
  const std::int64_t id = db_.last_insert_rowid();
  tx.commit();
  return {StoreStatus::kOk, id, ""};
}

StoreResult MissionRepository::update(std::int64_t id, const mission::MissionSpec& spec) {
  if (auto bad = invalid(spec)) return *bad;
  Transaction tx(db_);
  auto taken = db_.prepare(
      "SELECT o.id FROM missions o JOIN missions m ON o.site_id = m.site_id "
      "WHERE m.id = ?1 AND o.name = ?2 AND o.id != ?1");
  taken.bind(1, id).bind(2, spec.name);
  if (taken.step())
    return {StoreStatus::kNameTaken, taken.column_int(0),
            "the site already has a mission named '" + spec.name + "'"};
  taken.reset();
  auto up = db_.prepare(
      "UPDATE missions SET name = ?2, ring_order_json = ?3, closure_s = ?4, dead_band_s = ?5, "
      "retries_per_ring = ?6, on_ring_failure = ?7, return_to_start = ?8, optimise_order = ?9, "
      "updated_utc = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE id = ?1");
  up.bind(1, id);
  bind_fields(up, spec);
  up.run();
  if (db_.changes() == 0)
    return {StoreStatus::kNotFound, 0, "no mission with id " + std::to_string(id)};
  tx.commit();
  return {StoreStatus::kOk, id, ""};
}

StoreResult MissionRepository::remove(std::int64_t id) {
  Transaction tx(db_);
  auto runs = db_.prepare("SELECT count(*) FROM runs WHERE mission_id = ?1");
  runs.bind(1, id);
  runs.step();
  if (const auto n = runs.column_int(0); n > 0)
    return {StoreStatus::kInUse, id,
            "mission " + std::to_string(id) + " has " + std::to_string(n) +
                " run(s) that refer to it; it stays (disable its schedules instead)"};
  runs.reset();
  db_.prepare("DELETE FROM missions WHERE id = ?1").bind(1, id).run();
  if (db_.changes() == 0)
    return {StoreStatus::kNotFound, 0, "no mission with id " + std::to_string(id)};
  tx.commit();
  return {StoreStatus::kOk, id, ""};
}

std::optional<MissionRow> MissionRepository::find(std::int64_t id) {
  auto st = db_.prepare(std::string("SELECT ") + kColumns +
                        " FROM missions m JOIN sites s ON m.site_id = s.id WHERE m.id = ?1");
  st.bind(1, id);
  if (!st.step()) return std::nullopt;
  return read_row(st);
}

std::vector<MissionRow> MissionRepository::list(const std::string& site) {
  auto st = db_.prepare(std::string("SELECT ") + kColumns +
                        " FROM missions m JOIN sites s ON m.site_id = s.id "
                        "WHERE ?1 IS NULL OR s.name = ?1 ORDER BY m.id");
  st.bind_or_null(1, site);
  std::vector<MissionRow> out;
  while (st.step()) out.push_back(read_row(st));
  return out;
}

}  // namespace we::db
