#pragma once

#include <filesystem>
#include <istream>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "robot/gas/flux.hpp"

namespace we::gas {

/// A file that cannot be read; the message names file, line and field.
class ImportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A LI-COR trace-gas analyzer text file (LI-7810, LI-7820, ...): five
/// header lines, DATAH (names), DATAU (units), then DATA rows at 1 Hz.
struct AnalyzerSeries {
  std::string source;
  std::string model;
  std::string serial;
  std::string software_version;
  std::string timezone;  ///< of the DATE/TIME columns; times here are UTC
  std::vector<std::string> columns;
  std::map<std::string, std::string> units;
  std::vector<double> t_unix_s;                        ///< SECONDS + NANOSECONDS: UTC
  std::map<std::string, std::vector<double>> numeric;  ///< every numeric column, NaN where empty
  std::vector<std::string> remarks;

  /// A numeric column, or nullptr.
  const std::vector<double>* column(const std::string& name) const;
  /// The gases this file has (CO2, CH4, N2O columns).
  std::vector<Gas> gases() const;
};

/// Parses the native .data format. Tolerates repeated DATAU lines and empty
/// REMARK fields written as two adjacent tabs. Throws ImportError.
AnalyzerSeries parse_licor_data(std::istream& in, const std::string& source);
AnalyzerSeries read_licor_data(const std::filesystem::path& file);

/// The clock a closure is cut on.
///  - kWholeSecond: goFlux's (import.LI7810/LI7820 then autoID): each row at
///    its whole-second time stamp, so a window [a, b] holds b - a + 1 rows
///    at 1 Hz, both ends counted. Here the whole second is SECONDS (UTC);
///    goFlux reads the same second from DATE + TIME (local wall clock).
///  - kExact: SECONDS + NANOSECONDS, the instrument's own time of each row.
enum class SampleClock { kWholeSecond, kExact };

/// The samples of `gas` in [start, start + duration] as a closure (t = 0 at
/// start), with H2O when the file has it. Empty concentrations are skipped.
Closure closure_from_series(const AnalyzerSeries& series, Gas gas, double start_unix_s,
                            double duration_s, const Chamber& chamber, const std::string& id,
                            SampleClock clock = SampleClock::kWholeSecond);

/// "2022-12-05T08:39:31Z", "2022-12-05 08:39:31" (UTC) or with a +hh:mm
/// offset -> Unix seconds. Empty on a malformed string.
std::optional<double> parse_iso8601_utc(const std::string& s);

}  // namespace we::gas
