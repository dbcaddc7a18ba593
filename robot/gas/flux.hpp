#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace we::gas {

enum class Gas { kCo2, kCh4, kN2o };
std::string_view to_string(Gas gas);
std::optional<Gas> gas_from_string(std::string_view s);
/// "ppm" for CO2 (flux in umol m-2 s-1), "ppb" for CH4 and N2O (nmol m-2 s-1).
std::string_view concentration_units(Gas gas);
std::string_view flux_units(Gas gas);
/// 1-sigma precision of the LI-7810 (CO2 3.5 ppm, CH4 0.6 ppb) and LI-7820
/// (N2O 0.4 ppb), the defaults goFlux's importers use.
double default_precision(Gas gas);

/// Where the exponential (Hutchinson-Mosier) model's flux is read. Both fit
/// the same curve C(t) = Cs + (C0 - Cs) exp(-kappa t) to the window after
/// the dead band; they differ in where the slope is taken:
///  - kGoflux: goFlux (Rheault et al. 2024, R/HM.flux.R): C0 is a free
///    parameter of the fit and the slope is read at the start of the window
///    (the end of the dead band), kappa bounded to [0, kappa_max].
///  - kLicor: LI-COR (LI-8100A manual, eq. 4-10/4-11; SoilFluxPro): C0 is
///    the concentration measured at closure and the slope is read at t0,
///    where the fitted curve crosses C0.
enum class HmMethod { kGoflux, kLicor };
std::string_view to_string(HmMethod method);
std::optional<HmMethod> hm_method_from_string(std::string_view s);

/// The chamber during one closure, SI units.
struct Chamber {
  double area_m2 = 0.0318;        ///< collar area
  double volume_m3 = 0.00068296;  ///< headspace + tubing + analyzer cell
  double pressure_pa = 101325.0;
  double temperature_k = 288.15;
};

/// One closure of one gas: times [s] since the chamber closed and the
/// concentrations in the gas's units (dry mole fraction), with H2O [ppm] for
/// the dilution term when known.
struct Closure {
  std::string id;
  Gas gas = Gas::kCo2;
  std::vector<double> t_s;
  std::vector<double> conc;
  std::vector<double> h2o_ppm;  ///< empty, or one per sample
  /// Empty, or the chamber air's temperature per sample [K] (NaN where
  /// none): the first of the window replaces chamber.temperature_k in the
  /// flux term, as goFlux's Tcham (a chamber warms in sun during a closure).
  std::vector<double> temperature_k;
  Chamber chamber;
};

/// Sudden steps in a closure's concentration: CH4 ebullition (a bubble
/// adds tens to thousands of ppb at once, frequent in wetlands) or a fall
/// when the seal breaks. Each candidate time is tested with a line of one
/// slope and a jump fitted to the samples on both sides (a gap left out for
/// the analyzer's response), the jump against its own standard error from
/// the noise (the median absolute first difference): a smooth closure,
/// linear or exponential, bends too little over a minute to pass.
struct StepParams {
  bool enabled = true;
  double window_s = 20.0;     ///< samples on each side of a candidate [s]
  double min_window_s = 5.0;  ///< near the window's ends, at least this much a side [s]
  double gap_s = 10.0;        ///< left out at the step: tubing mixing and cell response [s]
  /// The analyzer's first-order response through its tubing [s]: a large
  /// step's tail is left out until it is below the noise, response_tau_s
  /// ln(|jump| / sigma) after the step (a 1000 ppb bubble: 22 s at 3 s).
  double response_tau_s = 3.0;
  double threshold_sigma = 6.0;  ///< |jump| over its standard error to be a step
  double min_precisions = 3.0;   ///< and at least this many analyzer precisions
  /// Fit the diffusive flux with the rises taken out (the samples after a
  /// rise lowered by it, the gap left out); falls are flagged, never removed.
  bool remove_rises = true;
  std::vector<std::string> validate() const;
};

/// One step found in a closure.
struct ConcentrationStep {
  double t_s = 0.0;   ///< the middle of the gap, since closure [s]
  double size = 0.0;  ///< the jump [gas units]; > 0 a rise
  double z = 0.0;     ///< the jump over its standard error
  /// The samples the step's response spans, left out of the fits when it
  /// is removed: its gap, or from the first gap to the last of a large
  /// step whose slow tail passed as a second, smaller step [s].
  double from_s = 0.0;
  double to_s = 0.0;
  bool removed = false;
};

/// The steps in samples (t_s sorted ascending, conc in gas units) with
/// `precision` the analyzer's 1 sigma. Empty when disabled or too short.
std::vector<ConcentrationStep> detect_steps(const std::vector<double>& t_s,
                                            const std::vector<double>& conc,
                                            const StepParams& params, double precision);

/// One analyzer record of a closure, from whichever analyzer: NaN for what
/// it does not measure, so each record carries its own analyzer's H2O.
struct ClosureSample {
  double t_s = 0.0;  ///< since the chamber touched down [s]
  double co2_ppm = 0.0;
  double ch4_ppb = 0.0;
  double n2o_ppb = 0.0;
  double h2o_ppm = 0.0;
  double chamber_temperature_k = 0.0;  ///< the chamber's thermistor; NaN when none
};

/// The closure of `gas`: the samples with a finite value of it, their H2O
/// and chamber temperatures (empty t_s when no analyzer measured it).
Closure closure_of(Gas gas, const std::vector<ClosureSample>& samples, const Chamber& chamber,
                   std::string id);

/// How to cut and judge a closure. Thresholds follow goFlux's best.flux()
/// defaults (Rheault et al. 2024).
struct FluxParams {
  double dead_band_s = 20.0;               ///< ignore this long after closure (mixing) [s]
  double crop_end_s = 0.0;                 ///< ignore this long before opening [s]
  HmMethod hm_method = HmMethod::kGoflux;  ///< the HM flux that is reported and chosen from
  /// LI-COR's C0: the level of the samples in the first c0_window_s after
  /// closure [s], widened until it holds c0_min_samples of them.
  double c0_window_s = 10.0;
  int c0_min_samples = 10;
  std::optional<double> precision;  ///< analyzer 1 sigma in gas units; default per gas
  bool cap_kappa = true;  ///< bound the exponential's kappa by kappa_max (goFlux); false as LI-COR
  double g_factor_limit = 2.0;     ///< HM/LM ratio beyond which LM is chosen
  double kappa_ratio_limit = 1.0;  ///< |kappa / kappa_max| beyond which LM is chosen
  double p_value_limit = 0.05;  ///< LM slope p-value above which the flux is flagged not detectable
  int min_observations = 60;    ///< fewer observations are flagged
  bool dry_correction = false;  ///< concentrations are wet: divide by (1 - H2O) first
  StepParams steps;             ///< ebullition and seal breaks

  std::vector<std::string> validate() const;
};

struct LinearFit {
  bool ok = false;
  double dcdt_per_s = 0.0;  ///< slope [gas units / s]
  double intercept = 0.0;   ///< at the window start
  double r2 = 0.0;          ///< plain R^2 = 1 - RSS / TSS
  double r2_adj = 0.0;      ///< adjusted R^2: goFlux's LM.r2
  double rmse = 0.0;        ///< sqrt(RSS / n), as goFlux
  double mae = 0.0;
  double se = 0.0;       ///< standard error of the flux (slope SE x flux term)
  double p_value = 1.0;  ///< two-sided t-test of the slope
  double aicc = 0.0;     ///< K = 3 (slope, intercept, sigma)
  double rss = 0.0;
  double flux = 0.0;
};

/// C(t) = Cs + (C0 - Cs) exp(-kappa (t - t0)), the exponential model with
/// its flux read as `method` says.
struct ExponentialFit {
  bool ok = false;
  HmMethod method = HmMethod::kGoflux;
  double dcdt0_per_s = 0.0;  ///< f'(t0) = kappa (Cs - C0)
  double kappa_per_s = 0.0;
  double c0 = 0.0;      ///< goFlux: f at the window start; LI-COR: measured at closure
  double cs = 0.0;      ///< asymptote (goFlux's Ci)
  double t0_s = 0.0;    ///< where the slope is read, since closure
  int c0_samples = 0;   ///< LI-COR: samples in the C0 regression (0: C0 = f(window start))
  double r2 = 0.0;      ///< plain R^2 = 1 - RSS / TSS
  double r2_adj = 0.0;  ///< adjusted R^2 of fitted on measured: goFlux's HM.r2
  double rmse = 0.0;
  double mae = 0.0;
  double se = 0.0;    ///< flux standard error (delta method)
  double aicc = 0.0;  ///< K = 4
  double rss = 0.0;
  double flux = 0.0;
  int evaluations = 0;
};

struct FluxResult {
  std::string id;
  Gas gas = Gas::kCo2;
  int n = 0;  ///< observations in the window
  double window_start_s = 0.0;
  double window_end_s = 0.0;
  double flux_term = 0.0;  ///< V P (1 - H2O) / (R A T) [mol m-2]
  LinearFit lm;
  ExponentialFit hm;  ///< the chosen method's (params.hm_method): one of the two below
  ExponentialFit hm_goflux;
  ExponentialFit hm_licor;
  double mdf = 0.0;         ///< minimal detectable flux (Christiansen 2015) [flux units]
  double kappa_max = 0.0;   ///< [1/s] (Hueppi 2018)
  double g_factor = 0.0;    ///< HM / LM
  std::string best = "lm";  ///< "lm" or "hm"
  double best_flux = 0.0;
  /// Steps found in the window; when rises were removed, every fit above
  /// is of the rest (the diffusive flux) and `step_flux` is what the rises
  /// add over the window (ebullition) [flux units].
  std::vector<ConcentrationStep> steps;
  double step_flux = 0.0;
  double temperature_k = 0.0;         ///< the flux term's chamber temperature [K]
  bool temperature_measured = false;  ///< it came from the samples, not the Chamber
  std::vector<std::string> flags;     ///< our notes, in words
  /// goFlux's best.flux() columns, with its texts, rounding and order, so
  /// that a closure gets the same notes as in goFlux ("" when none).
  struct Goflux {
    int hm_score = 0;  ///< MAE, RMSE, SE and AICc points against HM
    int lm_score = 0;
    std::string hm_diagnose;
    std::string lm_diagnose;
    std::string quality_check;  ///< " | "-joined
    double mdf_lim = 0.0;       ///< MDF rounded as goFlux compares it
  } goflux;
};

/// Both models and the goFlux-style diagnostics for one closure. Expected
/// problems (too few points, a singular fit) come back as flags and ok=false
/// fits, never as exceptions. Throws std::invalid_argument for misuse
/// (mismatched vector sizes, invalid params or chamber).
FluxResult compute_flux(const Closure& closure, const FluxParams& params = {});

/// The flux term V P (1 - w) / (R A T) [mol m-2], with w the H2O mole fraction.
double flux_term(const Chamber& chamber, double h2o_mole_fraction);

}  // namespace we::gas
