#include "cli/db_commands.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "db/backup.hpp"
#include "db/database.hpp"
#include "db/dataset_export.hpp"
#include "db/migrations.hpp"

namespace we::server {

namespace {

/// A progress line on stderr when it is a terminal; nothing in a pipe or a log.
class ProgressLine {
 public:
  explicit ProgressLine(std::string what) : what_(std::move(what)), tty_(::isatty(2) == 1) {}
  void operator()(std::int64_t done, std::int64_t total) const {
    if (!tty_ || total <= 0) return;
    const int pct = static_cast<int>(100 * done / total);
    const int bar = pct / 4;
    std::fprintf(stderr, "\r%s [%.*s%*s] %3d %% (%lld / %lld)", what_.c_str(), bar,
                 "#########################", 25 - bar, "", pct, static_cast<long long>(done),
                 static_cast<long long>(total));
    std::fflush(stderr);
  }
  void done() const {
    if (tty_) std::fprintf(stderr, "\n");
  }

 private:
  std::string what_;
  bool tty_;
};

bool existing_file(const std::string& path) {
  if (std::filesystem::is_regular_file(path)) return true;
  std::cerr << "wetexplorer: " << path << ": no such database file\n";
  return false;
}

}  // namespace

int run_export(const ExportCli& cli) {
  const auto format = db::parse_export_format(cli.format);
  if (!format) {
    std::cerr << "wetexplorer export: --format must be csv, fluxes-csv, geojson or json (got '"
              << cli.format << "')\n";
    return 2;
  }
  if (!existing_file(cli.db)) return 2;
  try {
    db::Database database(cli.db, 5000, db::Database::Mode::kReadOnly);
    db::ExportFilter filter;
    filter.site = cli.site;
    filter.ring = cli.ring;
    if (cli.run >= 0) filter.run = cli.run;
    for (auto [flag, text, slot] : {std::tuple{"--from", &cli.from, &filter.from_unix_s},
                                    std::tuple{"--to", &cli.to, &filter.to_unix_s}}) {
      if (text->empty()) continue;
      *slot = db::parse_iso_utc(database, *text);
      if (!*slot) {
        std::cerr << "wetexplorer export: " << flag << ": not an ISO 8601 time (got '" << *text
                  << "'; e.g. 2026-06-01T00:00:00Z)\n";
        return 2;
      }
    }
    if (filter.from_unix_s && filter.to_unix_s && *filter.to_unix_s <= *filter.from_unix_s) {
      std::cerr << "wetexplorer export: --to must be after --from\n";
      return 2;
    }
    const ProgressLine progress("exporting");
    db::ExportSummary summary;
    if (cli.out == "-") {
      summary = db::export_dataset(database, *format, filter, std::cout);
    } else {
      // Into OUT.part, renamed at the end: OUT is never half written.
      const std::string part = cli.out + ".part";
      {
        std::ofstream file(part, std::ios::binary | std::ios::trunc);
        if (!file) {
          std::cerr << "wetexplorer export: " << part << ": cannot write\n";
          return 2;
        }
        try {
          summary = db::export_dataset(database, *format, filter, file, std::cref(progress));
        } catch (...) {
          file.close();
          std::filesystem::remove(part);
          throw;
        }
      }
      std::filesystem::rename(part, cli.out);
      progress.done();
    }
    if (summary.rows == 0) {
      std::cerr << "wetexplorer export: nothing matches the selection; wrote an empty "
                << cli.format << " file to " << cli.out << "\n";
    } else {
      std::cerr << "wetexplorer export: " << summary.rows << " rows from " << summary.visits
                << " closures to " << cli.out << "\n";
    }
    return 0;
  } catch (const db::ExportError& e) {
    std::cerr << "wetexplorer export: " << e.what() << "\n";
    return 2;
  } catch (const db::DbError& e) {
    std::cerr << "wetexplorer export: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "wetexplorer export: " << e.what() << "\n";
    return 1;
  }
}

int run_db_backup(const std::string& db, const std::string& out) {
  if (!existing_file(db)) return 2;
  try {
    const ProgressLine progress("backing up");
    const auto s = db::backup_database(db, out, std::cref(progress));
    progress.done();
    std::cerr << "wetexplorer db backup: " << s.pages << " pages (" << s.bytes << " bytes) to "
              << out << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "wetexplorer db backup: " << e.what() << "\n";
    return 2;
  }
}

int run_db_migrate(const std::string& db) {
  if (!existing_file(db)) return 2;
  try {
    db::Database database(db);
    const int before = database.user_version();
    const int after = db::migrate(database);
    std::cerr << "wetexplorer db migrate: " << db << " schema version " << before << " -> " << after
              << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "wetexplorer db migrate: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace we::server
