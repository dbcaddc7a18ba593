#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "db/database.hpp"
#include "robot/site/site.hpp"

namespace we::db {

/// Sites, rings and no-go zones in the database.
class SiteRepository {
 public:
  explicit SiteRepository(Database& db) : db_(db) {}

  /// Inserts or updates the site by name in one transaction. Rings are
  /// matched by name and updated in place (their ids, and so the visits that
  /// refer to them, survive); rings missing from `site` are marked retired,
  /// never deleted. No-go zones are replaced. Returns the site id.
  std::int64_t upsert(const site::Site& site);
  /// The site with its active rings and zones, or empty if unknown.
  std::optional<site::Site> load(const std::string& name);

 private:
  Database& db_;
};

}  // namespace we::db
