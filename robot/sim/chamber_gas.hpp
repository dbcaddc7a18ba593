#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "robot/hal/analyzer.hpp"
#include "robot/sim/gauss_markov.hpp"

namespace we::sim {

/// The twin's chamber, the peat under each collar and the two analyzers
/// (issue 19 item 5). Nothing here is the flux analysis's model: the
/// headspace is fed by diffusion out of a soil column whose gradient the
/// rising headspace flattens (Livingston and Hutchinson 1995), so the
/// exponential (Hutchinson-Mosier) curve the analysis fits is only an
/// approximation of it. Figures marked "assumption" have no datasheet
/// behind them; README "Twin fidelity" lists them.
struct ChamberGasParams {
  double volume_m3 = 0.004244;  ///< LI-8200-01S headspace + tubing + cells [m3]
  double area_m2 = 0.0318;      ///< collar area [m2]
  double pressure_pa = 101325.0;
  double ambient_co2_ppm = 420.0;
  double ambient_ch4_ppb = 1950.0;
  double ambient_n2o_ppb = 335.0;
  double h2o_ppm = 12000.0;

  // Air and chamber temperature.
  double air_temperature_k = 288.15;       ///< mean air (and peat) temperature [K]
  double air_temperature_sigma_k = 4.0;    ///< its slow drift, 1 sigma [K] (assumption)
  double air_temperature_tau_s = 10800.0;  ///< correlation time of the drift [s]
  /// A closure in full sun warms the chamber's air by this much [K]; each
  /// closure draws its sunshine uniformly from none to full. Closed
  /// chambers warm by 1-5 K in sun over minutes (assumption within that).
  double sun_warming_k = 3.0;
  double warming_tau_s = 150.0;     ///< time constant of that warming [s]
  double thermistor_noise_k = 0.1;  ///< the chamber thermistor, 1 sigma [K]

  // Peat under a collar: a column of air-filled pores down to the water
  // table (no gas-phase transport below it), drawn per collar.
  double water_table_min_m = 0.10;  ///< depth of the water table below the surface [m]
  double water_table_max_m = 0.35;
  double air_porosity_min = 0.15;  ///< air-filled porosity of the peat [-]
  double air_porosity_max = 0.50;
  double total_porosity = 0.90;  ///< peat (Millington-Quirk tortuosity) [-]
  /// Free-air diffusivity of CO2 at 273 K [m2/s] (Massman 1998); CH4 and
  /// N2O scale by their own (x1.40, x1.03).
  double co2_free_air_diffusivity_m2_s = 1.39e-5;
  /// CO2 and N2O are produced near the surface (roots, oxic peat), falling
  /// off with this depth scale [m]; CH4 above the water table, rising
  /// towards it with this scale (methanogenesis in the saturated peat).
  double production_depth_m = 0.05;
  double ch4_production_depth_m = 0.05;
  int soil_layers = 20;

  // Leaks.
  double kappa_leak_per_s = 0.1;  ///< exchange with outside air when not sealed [1/s]
  /// A sealed chamber still exchanges this much air [1/s]: a gasket's own
  /// leak, then more as the TCP is off the collar's centre (at the seal
  /// radius) and the collar tilts (at the gimbal's compliance). Assumptions:
  /// a small leak of 1e-4 /s bends a five-minute closure by about 1.5 %.
  double leak_base_per_s = 1.0e-5;
  double leak_at_seal_radius_per_s = 3.0e-4;
  double leak_at_compliance_per_s = 3.0e-4;

  // Tubing and cells: the analyzers sample the headspace through 3 m of
  // tubing (transport delay) into their cells (first-order mixing).
  double tubing_delay_s = 6.0;
  double mixing_tau_s = 3.0;

  // CH4 ebullition: bubbles rise into the chamber at random (Poisson) and
  // add a step to its CH4. A collar's rate is the mean times a log-normal
  // factor (some collars bubble, most hardly). A step of 1 ppb is about
  // 4 nL of CH4 in this headspace: a 1 mm bubble of half CH4 makes 60 ppb.
  double ebullition_per_h = 4.0;           ///< mean over collars, while the chamber is down
  double ebullition_rate_sigma_log = 1.0;  ///< spread of the collars' rates (natural log)
  double ebullition_median_ppb = 150.0;    ///< median step
  double ebullition_sigma_log = 1.0;       ///< spread of the steps (natural log)
  double ebullition_min_ppb = 20.0;        ///< smaller bubbles dissolve before the surface

  // Analyzers: the published 1 sigma at 1 Hz (LI-7810 CO2 3.5 ppm, CH4
  // 0.6 ppb; LI-7820 N2O 0.4 ppb), goFlux's precisions.
  double co2_noise_ppm = 3.5;
  double ch4_noise_ppb = 0.6;
  double n2o_noise_ppb = 0.4;
  double h2o_noise_ppm = 45.0;
  double report_rate_hz = 1.0;

  std::vector<std::string> validate() const;
};

/// What the chamber rests on at one step, from the twin's geometry.
struct ChamberContact {
  bool resting = false;  ///< the rim rests on something (a collar or the ground)
  bool sealed = false;   ///< on a collar within the seal's reach (else kappa_leak)
  int ring = -1;         ///< index of the collar under it, -1 for the ground
  /// The collar's undisturbed fluxes (CO2 umol, CH4 and N2O nmol m-2 s-1):
  /// what the peat emits before any chamber lands, the truth fluxes are graded on.
  double flux_co2 = 0.0;
  double flux_ch4 = 0.0;
  double flux_n2o = 0.0;
  double placement_ratio = 0.0;  ///< TCP to collar centre over the seal radius
  double tilt_ratio = 0.0;       ///< collar tilt over the gimbal's compliance
};

/// One bubble that reached a closed chamber (truth for tests and benchmarks).
struct EbullitionEvent {
  int landing = 0;  ///< which touch-down (1 = the first)
  int ring = -1;
  double closure_s = 0.0;  ///< since the chamber touched down [s]
  double ch4_ppb = 0.0;    ///< the step in the headspace
};

class ChamberGas {
 public:
  /// Throws std::invalid_argument on invalid params.
  ChamberGas(const ChamberGasParams& params, std::uint64_t seed);

  void step(double dt, const ChamberContact& contact);
  void sample(double now_s, time::Time stamp);
  /// Silent: the analyzers measure on but send nothing (their network link
  /// or their MQTT broker is down).
  void set_silent(bool silent) { silent_ = silent; }

  /// The headspace (truth), before the tubing.
  double co2_ppm() const { return head_[0]; }
  double ch4_ppb() const { return head_[1]; }
  double n2o_ppb() const { return head_[2]; }
  /// What reaches the analyzers' cells (delayed and mixed), noise-free.
  double cell_co2_ppm() const { return cell_[0]; }
  double cell_ch4_ppb() const { return cell_[1]; }
  /// The chamber air's true temperature [K].
  double chamber_temperature_k() const { return chamber_t_k_; }
  /// V P (1 - w) / (R A T) at the chamber's temperature now [mol m-2].
  double flux_term() const;
  /// What the peat under the chamber emits into it now [gas flux units]:
  /// the undisturbed flux at touch-down, less as the headspace rises.
  double surface_flux(int gas) const { return surface_flux_[static_cast<std::size_t>(gas)]; }
  /// The sealed leak rate in force now [1/s] (0 when raised).
  double leak_per_s() const { return leak_per_s_; }
  const std::vector<EbullitionEvent>& ebullition_events() const { return events_; }
  int landings() const { return landings_; }

  hal::Analyzer& li7810() { return li7810_; }
  hal::Analyzer& li7820() { return li7820_; }

 private:
  class SimAnalyzer final : public hal::Analyzer {
   public:
    explicit SimAnalyzer(std::string model) : model_(std::move(model)) {}
    const std::string& model() const override { return model_; }
    std::optional<hal::AnalyzerRecord> poll() override {
      auto out = pending_;
      pending_.reset();
      return out;
    }
    std::string model_;
    std::optional<hal::AnalyzerRecord> pending_;
  };

  /// The air-filled pores of the peat under one collar, per gas: mole
  /// fractions (in the gas's units) of `layers` cells from the surface
  /// down to the water table.
  struct Column {
    double depth_m = 0.0;
    double air_porosity = 0.0;
    double diffusivity_m2_s = 0.0;  ///< CO2's effective; the others scale
    double ebullition_per_s = 0.0;
    std::array<double, 3> flux{};               ///< the undisturbed fluxes its sources are set for
    std::array<std::vector<double>, 3> source;  ///< each cell's share of the flux (sum 1)
    std::array<std::vector<double>, 3> x;
    double last_s = 0.0;  ///< when it was last advanced
  };

  Column& column(int ring, const ChamberContact& contact);
  void set_steady(Column& col, int gas) const;
  /// Backward Euler over dt of the column, coupled to the headspace when
  /// `head_capacity` > 0 (else the surface sits at ambient).
  void advance(Column& col, int gas, double dt, double head_capacity, double leak);
  void advance_gas(double dt, const ChamberContact& contact);
  void relax(Column& col);

  ChamberGasParams params_;
  std::uint64_t seed_;
  std::mt19937_64 rng_;        ///< analyzer noise
  std::mt19937_64 event_rng_;  ///< bubbles, sunshine
  std::mt19937_64 air_rng_;
  GaussMarkov air_drift_;
  std::array<double, 3> ambient_{};
  std::array<double, 3> head_{};
  std::array<double, 3> cell_{};
  std::array<double, 3> surface_flux_{};
  std::map<int, Column> columns_;
  /// Headspace samples for the tubing's delay: time, CO2, CH4, N2O.
  std::deque<std::array<double, 4>> line_;
  double t_s_ = 0.0;
  double pending_s_ = 0.0;
  ChamberContact last_contact_;        ///< of the last gas step (a landing is a change)
  ChamberContact pending_contact_;     ///< of the time not yet stepped
  std::vector<double> a_, b_, c_, d_;  ///< the solver's rows, kept to spare allocations
  double air_t_k_ = 0.0;
  double chamber_t_k_ = 0.0;
  double sun_k_ = 0.0;
  double closure_s_ = 0.0;
  double leak_per_s_ = 0.0;
  int landings_ = 0;
  std::vector<EbullitionEvent> events_;
  double next_sample_s_ = 0.0;
  bool silent_ = false;
  SimAnalyzer li7810_{"LI-7810"};
  SimAnalyzer li7820_{"LI-7820"};
};

}  // namespace we::sim
