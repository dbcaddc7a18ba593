#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "db/database.hpp"
#include "robot/mission/mission.hpp"

namespace we::db {

/// What a write to the mission or schedule store came to; the expected
/// refusals are values, SQLite's failures DbError.
enum class StoreStatus {
  kOk,
  kNotFound,   ///< no row with that id (or no such site or mission to refer to)
  kNameTaken,  ///< another row has that name (on that site, for missions)
  kInUse,      ///< rows refer to it (a mission with runs) and it must stay
  kInvalid,    ///< the row breaks a rule of the spec
};
const char* to_string(StoreStatus s);

struct StoreResult {
  StoreStatus status = StoreStatus::kOk;
  std::int64_t id = 0;  ///< the row's id when ok
  std::string message;  ///< why not, for people
  bool ok() const { return status == StoreStatus::kOk; }
};

struct MissionRow {
  std::int64_t id = 0;
  mission::MissionSpec spec;  ///< spec.site is the site's name
  std::string created_utc;
  std::string updated_utc;  ///< "" until changed
};

/// Stored missions (table `missions`): a named, reusable MissionSpec of a
/// site. A mission's rings are checked against the robot's site by the
/// caller (taught rings live in the robot before they reach this table).
class MissionRepository {
 public:
  explicit MissionRepository(Database& db) : db_(db) {}

  /// Validates, then inserts; kNameTaken when the site has a mission of
  /// that name, kNotFound when the site is unknown.
  StoreResult add(const mission::MissionSpec& spec);
  /// Replaces every field of mission `id` (its site stays).
  StoreResult update(std::int64_t id, const mission::MissionSpec& spec);
  /// kInUse when runs refer to it (they keep their mission); its schedules go with it.
  StoreResult remove(std::int64_t id);
  std::optional<MissionRow> find(std::int64_t id);
  /// All missions, or a site's ("" for all), by id.
  std::vector<MissionRow> list(const std::string& site = "");

 private:
  Database& db_;
};

}  // namespace we::db
