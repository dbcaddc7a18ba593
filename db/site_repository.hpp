#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "db/database.hpp"
#include "robot/site/site.hpp"

namespace we::db {

/// A stored site in a list: what it is, not what it holds.
struct SiteSummary {
  std::int64_t id = 0;
  std::string name;
  geometry::Wgs84 datum;
  std::string time_zone;
  int rings = 0;  ///< active ones
  int zones = 0;
  std::string updated_utc;
};

/// Sites, rings and no-go zones in the database.
class SiteRepository {
 public:
  explicit SiteRepository(Database& db) : db_(db) {}

  /// Loads a site file's content (at every start) in one transaction. Rings
  /// are matched by name and updated in place (their ids, and so the visits
  /// that refer to them, survive); rings missing from `site` are marked
  /// retired, never deleted. No-go zones are replaced. A ring taught in the
  /// field or put or retired through the API, and zones replaced through the
  /// API, are newer than the file and left as they are. Returns the site id.
  std::int64_t upsert(const site::Site& site);
  /// The site with its active rings and zones, or empty if unknown.
  std::optional<site::Site> load(const std::string& name);

  std::vector<SiteSummary> list();
  std::optional<std::int64_t> id_of(const std::string& name);
  std::optional<std::string> name_of(std::int64_t id);
  /// A new site with no rings or zones; empty when the name is taken.
  std::optional<std::int64_t> create(const std::string& name, const geometry::Wgs84& datum,
                                     const std::string& time_zone);
  /// Sets a site's datum and time zone; false for an unknown id.
  bool update(std::int64_t id, const geometry::Wgs84& datum, const std::string& time_zone);
  /// What stands in the way of deleting a site: its missions and the ring
  /// visits (measurements) made on it. Both zero: remove() deletes it.
  struct Dependents {
    std::int64_t missions = 0;
    std::int64_t visits = 0;
  };
  Dependents dependents(std::int64_t id);
  /// Deletes the site with its rings and zones (the caller checked
  /// dependents()); false for an unknown id.
  bool remove(std::int64_t id);

  // Edits from the API: each marks what it wrote as edited, so the site
  // file no longer overwrites it. The site is named; false when unknown.
  // Each runs in the caller's transaction when one is open.
  /// Adds the ring or moves it (a retired one comes back); its WGS-84
  /// position is computed from the stored datum.
  bool put_ring(const std::string& site_name, const site::Ring& ring);
  /// Marks the ring retired (its visits keep it); false when not active.
  bool retire_ring(const std::string& site_name, const std::string& ring_name);
  bool replace_zones(const std::string& site_name, const std::vector<site::NoGoZone>& zones);

 private:
  void write_zones(std::int64_t site_id, const std::vector<site::NoGoZone>& zones);
  void touch(std::int64_t site_id);

  Database& db_;
};

}  // namespace we::db
