#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "db/database.hpp"
#include "db/history_repository.hpp"

namespace we::db {

enum class ExportFormat {
  kSamplesCsv,  ///< raw concentrations per closure, goFlux's column names ("csv")
  kFluxesCsv,   ///< one row per closure and gas, both models' diagnostics ("fluxes-csv")
  kGeoJson,     ///< rings as RFC 7946 points with their latest fluxes ("geojson")
  kRunJson,     ///< whole runs: visits, fluxes, samples, events ("json")
};
/// "csv", "fluxes-csv", "geojson" or "json"; empty when unknown.
std::optional<ExportFormat> parse_export_format(std::string_view name);

/// What to export: the history's selection (its paging fields are not used).
using ExportFilter = HistoryQuery;

/// A selection that names what does not exist (a site, ring or run), or an
/// ambiguous ring name. The message names it.
class ExportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ExportSummary {
  std::uint64_t rows = 0;    ///< data rows (CSV), features (GeoJSON), runs (JSON)
  std::uint64_t visits = 0;  ///< closures selected
};

/// Called now and then with the rows written so far and the expected total.
using ExportProgress = std::function<void(std::uint64_t done, std::uint64_t total)>;

/// Streams the selection to `out` row by row: memory stays flat however large
/// the database. An empty selection writes a valid, empty file (a CSV
/// header, an empty FeatureCollection) and returns rows == 0. Throws
/// ExportError for a selection that names what is not there, DbError on a
/// database failure and std::ios_base::failure when `out` fails.
ExportSummary export_dataset(Database& db, ExportFormat format, const ExportFilter& filter,
                             std::ostream& out, const ExportProgress& progress = {});

/// An ISO 8601 time ("2026-06-01", "2026-06-01T03:00:00Z", "...+02:00") as
/// Unix seconds, read by SQLite's date functions; empty when it is not one.
std::optional<double> parse_iso_utc(Database& db, const std::string& iso);

}  // namespace we::db
