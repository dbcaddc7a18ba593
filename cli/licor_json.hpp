#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "robot/gas/flux.hpp"

namespace we::server {

/// LI-COR's own result for one gas from a Smart Chamber footer.
struct LicorFooterFlux {
  std::string gas;
  double f_o = 0.0;  ///< flux [nmol or umol m-2 s-1]
  double c_o = 0.0;
  double c_x = 0.0;
  double a = 0.0;  ///< kappa [1/s]
  double t_o = 0.0;
  double r2 = 0.0;
  double slope = 0.0;
  int n = 0;
};

/// One repetition of a LI-8200 Smart Chamber measurement: the closures of
/// every gas (dry values as the analyzer reports them), the dead band and
/// LI-COR's footer fluxes.
struct SmartChamberRep {
  std::string id;  ///< "<collar>/REP_<n>"
  double dead_band_s = 0.0;
  double start_unix_s =
      0.0;  ///< header Date in the header TimeZone is not converted; gps_time when present
  std::vector<gas::Closure> closures;
  std::vector<LicorFooterFlux> footer;
};

/// Which chamber volume a Smart Chamber closure is computed with.
///  - kTotalVolume: the header's TotalVolume, the one LI-COR's own footer
///    flux is computed with (the default: the footer is the instrument's
///    answer for the setup its operator configured).
///  - kGoflux: goFlux's import.LI8200: ChamVolume, or 4244.1 cm3 (the
///    Smart Chamber's own) when it is 0, plus Area x Offset.
enum class SmartChamberVolume { kTotalVolume, kGoflux };

/// Reads a Smart Chamber .json file (JSON stays out of the robot core, so
/// this importer lives here). Throws gas::ImportError naming the file and
/// the JSON path of the bad field.
std::vector<SmartChamberRep> read_smart_chamber_json(
    const std::filesystem::path& file,
    SmartChamberVolume volume = SmartChamberVolume::kTotalVolume);

}  // namespace we::server
