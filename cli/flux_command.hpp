#pragma once

#include <optional>
#include <string>
#include <vector>

#include "robot/gas/flux.hpp"

namespace we::server {

struct FluxCli {
  std::vector<std::string> files;
  std::string start_iso;    ///< closure start (UTC unless an offset is given)
  double duration_s = 0.0;  ///< closure length
  std::string aux;  ///< goFlux-style aux table: UniqueID, start.time, Area, Vtot, Tcham, Pcham
  std::optional<double> area_cm2;
  std::optional<double> volume_l;
  std::optional<double> dead_band_s;
  std::optional<double> crop_end_s;
  std::optional<double> pressure_kpa;
  std::optional<double> temperature_c;
  std::string gas;    ///< for CSV input: co2, ch4 or n2o
  std::string units;  ///< for CSV input: ppm or ppb
  bool json = false;
  bool csv = false;
  std::string hm = "goflux";           ///< the exponential flux reported and chosen from
  std::string clock = "whole-second";  ///< .data files: whole-second (goFlux) or exact
  std::string volume = "total";        ///< Smart Chamber .json: total (TotalVolume) or goflux
  bool no_kappa_cap = false;
  bool keep_steps = false;  ///< --keep-steps: rises found are flagged, not taken out of the fits
  bool wet = false;
};

/// One row of a goFlux-style auxiliary table: a closure's start and chamber.
struct AuxRow {
  std::string id;
  double start_unix_s = 0.0;  ///< start.time read as UTC unless it carries an offset
  gas::Chamber chamber;       ///< Area [cm2], Vtot [L], Tcham [C], Pcham [kPa] converted to SI
};

/// Reads a tab- or comma-separated aux table with the columns UniqueID,
/// start.time, Area, Vtot, Tcham, Pcham. Throws gas::ImportError naming the
/// file, line and field.
std::vector<AuxRow> read_aux(const std::string& file);

/// `wetexplorer flux`: per closure and gas, LM and HM fluxes with goFlux-style
/// diagnostics. Returns the exit code (2 for bad input, with the file, line
/// and field on stderr).
int run_flux(const FluxCli& cli);

}  // namespace we::server
