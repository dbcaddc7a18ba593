#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "db/database.hpp"
#include "db/mission_repository.hpp"
#include "robot/mission/schedule.hpp"

namespace we::db {

struct ScheduleRow {
  std::int64_t id = 0;
  /// spec.time_zone is the zone of the mission's site, not stored here.
  mission::ScheduleSpec spec;
  std::string mission_name;
  std::string site;
  /// The last occurrence the scheduler dealt with; those after it are due.
  mission::UnixSeconds last_due_utc_s = 0;
  std::string created_utc;
  std::string updated_utc;
};

/// One occurrence's outcome (table `schedule_firings`).
struct FiringRow {
  std::int64_t id = 0;
  std::int64_t schedule_id = 0;
  mission::UnixSeconds due_utc_s = 0;
  std::string decided_utc;
  /// requested (posted to the robot), started, skipped_active (the previous
  /// run still going), skipped_missed (late beyond the grace), refused.
  std::string outcome;
  std::int64_t missed = 0;  ///< earlier occurrences folded into this one
  std::string run_key;
  std::string message;
};

/// Schedules and their firings. A schedule's zone is its site's: the rule
/// is read with the site's time_zone, so a site that moves zone takes its
/// schedules with it.
class ScheduleRepository {
 public:
  explicit ScheduleRepository(Database& db) : db_(db) {}

  /// Validates (with the site's zone), then inserts with `last_due` (its
  /// creation time: nothing before it is due). kNotFound for an unknown
  /// mission, kNameTaken for a name in use.
  StoreResult add(mission::ScheduleSpec spec, mission::UnixSeconds last_due);
  /// Replaces the rule; `last_due` restarts it (occurrences of the old rule
  /// are not owed).
  StoreResult update(std::int64_t id, mission::ScheduleSpec spec, mission::UnixSeconds last_due);
  /// Enables or disables; enabling restarts it at `last_due`.
  StoreResult set_enabled(std::int64_t id, bool enabled, mission::UnixSeconds last_due);
  StoreResult remove(std::int64_t id);
  std::optional<ScheduleRow> find(std::int64_t id);
  std::vector<ScheduleRow> list();

  /// In one transaction: the firing row and the schedule's new last_due.
  /// Returns the firing's id.
  std::int64_t record_firing(const FiringRow& firing, mission::UnixSeconds last_due);
  /// A requested firing's final outcome; `message` is added to what the
  /// firing already says (why it ran), never replaces it.
  void set_firing_outcome(std::int64_t firing_id, const std::string& outcome,
                          const std::string& message);
  /// The schedule's firings, newest first.
  std::vector<FiringRow> firings(std::int64_t schedule_id, int limit = 50);
  /// The time zone of the stored mission's site; empty for no such mission.
  std::optional<std::string> time_zone_of_mission(std::int64_t mission_id);

 private:
  /// Why `spec` cannot be stored as schedule `id` (0: a new one): no such
  /// mission, a field error, a name in use. Sets spec.time_zone to the site's.
  std::optional<StoreResult> refusal(std::int64_t id, mission::ScheduleSpec& spec);
  Database& db_;
};

}  // namespace we::db
