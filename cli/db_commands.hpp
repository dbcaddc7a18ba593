#pragma once

#include <string>

namespace we::server {

struct ExportCli {
  std::string db;
  std::string format;  ///< csv, fluxes-csv, geojson, json
  std::string site;
  std::string ring;
  long long run = -1;  ///< -1: every run
  std::string from;    ///< ISO 8601
  std::string to;
  std::string out;  ///< file, or "-" for stdout
};

/// `wetexplorer export`: streams a selection of the database to a file (see
/// db::export_dataset). Exit 0 also for an empty selection (a header-only
/// file and a message); 2 for a bad selection, an unknown run, ring or site,
/// or a file that is not a WetExplorer database of this version.
int run_export(const ExportCli& cli);

/// `wetexplorer db backup --db FILE -o OUT`: an online copy (db::backup_database).
int run_db_backup(const std::string& db, const std::string& out);

/// `wetexplorer db migrate --db FILE`: upgrades the file in place.
int run_db_migrate(const std::string& db);

}  // namespace we::server
