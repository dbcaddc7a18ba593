#pragma once

#include <optional>
#include <string>

#include "robot/time/clock.hpp"

namespace we::hal {

/// One 1 Hz record of a trace-gas analyzer (LI-7810: CO2, CH4, H2O;
/// LI-7820: N2O, H2O). Concentrations in the analyzer's units, dry.
struct AnalyzerRecord {
  time::Time stamp{0};
  std::optional<double> co2_ppm;
  std::optional<double> ch4_ppb;
  std::optional<double> n2o_ppb;
  std::optional<double> h2o_ppm;
  /// The chamber's air, from its thermistor (the LI-8200 Smart Chamber
  /// logs it beside the analyzer's record); empty when none reports it.
  std::optional<double> chamber_temperature_k;
  double cell_temperature_k = 0.0;
  double cell_pressure_pa = 0.0;
  int diag = 0;  ///< 0 = healthy
};

class Analyzer {
 public:
  virtual ~Analyzer() = default;
  virtual const std::string& model() const = 0;
  /// The newest record, or empty when none arrived since the last poll.
  virtual std::optional<AnalyzerRecord> poll() = 0;
};

}  // namespace we::hal
