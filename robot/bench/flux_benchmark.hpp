#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "robot/gas/flux.hpp"
#include "robot/sim/chamber_gas.hpp"

namespace we::bench {

/// Closures on the twin's chamber (soil diffusion, tubing, sun, leaks,
/// bubbles, the analyzers' noise) run through the robot's own flux
/// analysis and graded against the undisturbed flux the collar emitted
/// before the chamber landed (issue 19 item 5). Each closure has its own
/// peat, fluxes, placement error and collar tilt, all drawn from the seed.
struct FluxBenchmarkOptions {
  sim::ChamberGasParams gas;  ///< the twin's
  gas::Chamber chamber;       ///< the robot's configured chamber
  gas::FluxParams flux;       ///< the robot's analysis
  double closure_s = 300.0;
  int closures = 200;
  std::uint64_t seed = 1;
  double seal_radius_m = 0.02;           ///< the twin's: TCP placement that still seals [m]
  double gimbal_compliance_rad = 0.087;  ///< the twin's: collar tilt the gimbal absorbs [rad]
  double max_placement_m = 0.012;        ///< placement errors drawn uniformly in this disc [m]
  double max_tilt_rad = 0.05;            ///< collar tilts drawn uniformly up to this [rad]
};

/// One gas over every closure: errors relative to the undisturbed flux.
struct FluxGasRow {
  std::string gas;
  int closures = 0;
  int graded = 0;                ///< closures whose true flux is above 10x the MDF
  double best_median = 0.0;      ///< the robot's chosen model, median relative error
  double best_p95_abs = 0.0;     ///< its 95th percentile of |relative error|
  double within_10pct = 0.0;     ///< fraction of graded closures within 10 %
  double hm_median = 0.0;        ///< the exponential (as configured) alone
  double lm_median = 0.0;        ///< the linear model alone: the curvature's bias
  double config_t_median = 0.0;  ///< best, with the configured temperature, not the thermistor's
  double config_t_p95_abs = 0.0;
  int steps_flagged = 0;  ///< steps the analysis found in this gas
};

struct FluxBenchmarkResult {
  std::array<FluxGasRow, 3> rows;
  /// CH4 bubbles: those reaching the analyzer inside the detectable span
  /// (after the dead band plus the shortest window, before the last gap
  /// and window), and what the analysis found.
  struct Ebullition {
    int events = 0;            ///< every bubble into a closed chamber
    int detectable = 0;        ///< arriving inside the detectable span
    int detected = 0;          ///< of those, inside the span of a rise found
    int false_rises = 0;       ///< CH4 rises found with no bubble near
    int false_falls = 0;       ///< CH4 falls found (none happen: a false "leak?" flag)
    int closures_with = 0;     ///< closures with at least one bubble
    double with_median = 0.0;  ///< CH4 best flux where every bubble was detectable, median error
    double with_p95_abs = 0.0;
    int closures_outside = 0;     ///< closures with a bubble outside the detectable span
    double outside_median = 0.0;  ///< their CH4 best flux, median relative error
    double outside_max_abs = 0.0;
    double without_median = 0.0;  ///< the closures without a bubble
  } ebullition;
  double ms_per_closure = 0.0;  ///< wall time, twin and analysis
};

FluxBenchmarkResult run_flux_benchmark(const FluxBenchmarkOptions& options);

}  // namespace we::bench
