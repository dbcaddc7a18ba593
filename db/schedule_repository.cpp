#include "db/schedule_repository.hpp"

namespace we::db {

namespace {

using mission::UnixSeconds;

constexpr const char* kColumns =
    "c.id, c.name, c.mission_id, m.name, s.name, s.time_zone, c.kind, c.anchor_utc, c.every_s, "
    "c.cron, c.window_start, c.window_end, c.catch_up, c.late_grace_s, c.end_utc, c.enabled, "
    "c.last_due_utc, c.created_utc, c.updated_utc";
constexpr const char* kFrom =
    " FROM schedules c JOIN missions m ON c.mission_id = m.id JOIN sites s ON m.site_id = s.id";

// Stored times are written by this code (format_utc), so a parse failure
// means someone edited the file by hand: say so, naming the value.
UnixSeconds stored_time(const std::string& text, const char* column) {
  std::string why;
  const auto t = mission::parse_time(text, "UTC", &why);
  if (!t) throw DbError(std::string("schedules.") + column + ": " + why);
  return *t;
}

ScheduleRow read_row(Statement& st) {
  ScheduleRow r;
  r.id = st.column_int(0);
  auto& s = r.spec;
  s.name = st.column_text(1);
  s.mission_id = st.column_int(2);
  r.mission_name = st.column_text(3);
  r.site = st.column_text(4);
  s.time_zone = st.column_text(5);
  s.kind = mission::parse_schedule_kind(st.column_text(6)).value_or(mission::ScheduleKind::kCron);
  if (!st.column_is_null(7)) s.anchor_utc_s = stored_time(st.column_text(7), "anchor_utc");
  if (!st.column_is_null(8)) s.every_s = st.column_int(8);
  if (!st.column_is_null(9)) s.cron = st.column_text(9);
  if (!st.column_is_null(10)) {
    const auto a = mission::parse_time_of_day(st.column_text(10));
    const auto b = mission::parse_time_of_day(st.column_text(11));
    if (!a || !b) throw DbError("schedules.window_start/window_end: not HH:MM");
    s.window = mission::LocalWindow{*a, *b};
  }
  s.catch_up = mission::parse_catch_up(st.column_text(12)).value_or(mission::CatchUpPolicy::kSkip);
  s.late_grace_s = st.column_double(13);
  if (!st.column_is_null(14)) s.end_utc_s = stored_time(st.column_text(14), "end_utc");
  s.enabled = st.column_int(15) != 0;
  r.last_due_utc_s = stored_time(st.column_text(16), "last_due_utc");
  r.created_utc = st.column_text(17);
  r.updated_utc = st.column_text(18);
  return r;
}

// Binds ?2..?14 of the insert and the update.
void bind_spec(Statement& st, const mission::ScheduleSpec& s, UnixSeconds last_due) {
  const bool interval = s.kind == mission::ScheduleKind::kInterval;
  st.bind(2, s.name).bind(3, s.mission_id).bind(4, mission::to_string(s.kind));
  if (interval) {
    st.bind(5, mission::format_utc(s.anchor_utc_s)).bind(6, s.every_s).bind_null(7);
  } else {
    st.bind_null(5).bind_null(6).bind(7, s.cron);
  }
  if (s.window) {
    st.bind(8, mission::format_time_of_day(s.window->start_min))
        .bind(9, mission::format_time_of_day(s.window->end_min));
  } else {
    st.bind_null(8).bind_null(9);
  }
  st.bind(10, mission::to_string(s.catch_up)).bind(11, s.late_grace_s);
  if (s.end_utc_s)
    st.bind(12, mission::format_utc(*s.end_utc_s));
  else
    st.bind_null(12);
  st.bind(13, s.enabled ? 1 : 0).bind(14, mission::format_utc(last_due));
}

}  // namespace

std::optional<std::string> ScheduleRepository::time_zone_of_mission(std::int64_t mission_id) {
  auto st = db_.prepare(
      "SELECT s.time_zone FROM missions m JOIN sites s ON m.site_id = s.id WHERE m.id = ?1");
  st.bind(1, mission_id);
  if (!st.step()) return std::nullopt;
  return st.column_text(0);
}

std::optional<StoreResult> ScheduleRepository::refusal(std::int64_t id,
                                                       mission::ScheduleSpec& spec) {
  const auto zone = time_zone_of_mission(spec.mission_id);
  if (!zone)
    return StoreResult{StoreStatus::kNotFound, 0,
                       "no mission with id " + std::to_string(spec.mission_id)};
  spec.time_zone = *zone;
  if (const auto errors = spec.validate(); !errors.empty())
    return StoreResult{StoreStatus::kInvalid, 0, errors.front()};
  auto taken = db_.prepare("SELECT id FROM schedules WHERE name = ?2 AND id != ?1");
  taken.bind(1, id).bind(2, spec.name);
  if (taken.step())
    return StoreResult{StoreStatus::kNameTaken, taken.column_int(0),
                       "a schedule named '" + spec.name + "' exists"};
  return std::nullopt;
}

StoreResult ScheduleRepository::add(mission::ScheduleSpec spec, UnixSeconds last_due) {
  Transaction tx(db_);
  if (auto refused = refusal(0, spec)) return *refused;
  auto ins = db_.prepare(
      "INSERT INTO schedules (name, mission_id, kind, anchor_utc, every_s, cron, window_start, "
      "window_end, catch_up, late_grace_s, end_utc, enabled, last_due_utc) "
      "VALUES (?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14)");
  bind_spec(ins, spec, last_due);
  ins.run();
  const std::int64_t id = db_.last_insert_rowid();
  tx.commit();
  return {StoreStatus::kOk, id, ""};
}

StoreResult ScheduleRepository::update(std::int64_t id, mission::ScheduleSpec spec,
                                       UnixSeconds last_due) {
  Transaction tx(db_);
  if (auto refused = refusal(id, spec)) return *refused;
  auto up = db_.prepare(
      "UPDATE schedules SET name = ?2, mission_id = ?3, kind = ?4, anchor_utc = ?5, every_s = ?6, "
      "cron = ?7, window_start = ?8, window_end = ?9, catch_up = ?10, late_grace_s = ?11, "
      "end_utc = ?12, enabled = ?13, last_due_utc = ?14, "
      "updated_utc = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE id = ?1");
  up.bind(1, id);
  bind_spec(up, spec, last_due);
  up.run();
  if (db_.changes() == 0)
    return {StoreStatus::kNotFound, 0, "no schedule with id " + std::to_string(id)};
  tx.commit();
  return {StoreStatus::kOk, id, ""};
}

StoreResult ScheduleRepository::set_enabled(std::int64_t id, bool enabled, UnixSeconds last_due) {
  auto up = db_.prepare(
      "UPDATE schedules SET enabled = ?2, last_due_utc = CASE WHEN ?2 AND NOT enabled THEN ?3 "
      "ELSE last_due_utc END, updated_utc = strftime('%Y-%m-%dT%H:%M:%fZ', 'now') WHERE id = ?1");
  up.bind(1, id).bind(2, enabled ? 1 : 0).bind(3, mission::format_utc(last_due));
  up.run();
  if (db_.changes() == 0)
    return {StoreStatus::kNotFound, 0, "no schedule with id " + std::to_string(id)};
  return {StoreStatus::kOk, id, ""};
}

StoreResult ScheduleRepository::remove(std::int64_t id) {
  db_.prepare("DELETE FROM schedules WHERE id = ?1").bind(1, id).run();
  if (db_.changes() == 0)
    return {StoreStatus::kNotFound, 0, "no schedule with id " + std::to_string(id)};
  return {StoreStatus::kOk, id, ""};
}

std::optional<ScheduleRow> ScheduleRepository::find(std::int64_t id) {
  auto st = db_.prepare(std::string("SELECT ") + kColumns + kFrom + " WHERE c.id = ?1");
  st.bind(1, id);
  if (!st.step()) return std::nullopt;
  return read_row(st);
}

std::vector<ScheduleRow> ScheduleRepository::list() {
  auto st = db_.prepare(std::string("SELECT ") + kColumns + kFrom + " ORDER BY c.id");
  std::vector<ScheduleRow> out;
  while (st.step()) out.push_back(read_row(st));
  return out;
}

std::int64_t ScheduleRepository::record_firing(const FiringRow& f, UnixSeconds last_due) {
  Transaction tx(db_);
  auto ins = db_.prepare(
      "INSERT INTO schedule_firings (schedule_id, due_utc, decided_utc, outcome, missed, run_key, "
      "message) VALUES (?1, ?2, strftime('%Y-%m-%dT%H:%M:%fZ', 'now'), ?3, ?4, ?5, ?6)");
  ins.bind(1, f.schedule_id).bind(2, mission::format_utc(f.due_utc_s)).bind(3, f.outcome);
  ins.bind(4, f.missed).bind_or_null(5, f.run_key).bind(6, f.message);
  ins.run();
  const std::int64_t id = db_.last_insert_rowid();
  db_.prepare("UPDATE schedules SET last_due_utc = ?2 WHERE id = ?1")
      .bind(1, f.schedule_id)
      .bind(2, mission::format_utc(last_due))
      .run();
  tx.commit();
  return id;
}

void ScheduleRepository::set_firing_outcome(std::int64_t firing_id, const std::string& outcome,
                                            const std::string& message) {
  db_.prepare(
         "UPDATE schedule_firings SET outcome = ?2, message = CASE WHEN ?3 = '' THEN message "
         "WHEN message = '' THEN ?3 ELSE message || '; ' || ?3 END WHERE id = ?1")
      .bind(1, firing_id)
      .bind(2, outcome)
      .bind(3, message)
      .run();
}

std::vector<FiringRow> ScheduleRepository::firings(std::int64_t schedule_id, int limit) {
  auto st = db_.prepare(
      "SELECT id, schedule_id, due_utc, decided_utc, outcome, missed, coalesce(run_key, ''), "
      "message FROM schedule_firings WHERE schedule_id = ?1 ORDER BY id DESC LIMIT ?2");
  st.bind(1, schedule_id).bind(2, limit);
  std::vector<FiringRow> out;
  while (st.step()) {
    FiringRow f;
    f.id = st.column_int(0);
    f.schedule_id = st.column_int(1);
    f.due_utc_s = stored_time(st.column_text(2), "due_utc");
    f.decided_utc = st.column_text(3);
    f.outcome = st.column_text(4);
    f.missed = st.column_int(5);
    f.run_key = st.column_text(6);
    f.message = st.column_text(7);
    out.push_back(std::move(f));
  }
  return out;
}

}  // namespace we::db
