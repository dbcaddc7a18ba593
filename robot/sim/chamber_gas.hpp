#pragma once

#include <random>
#include <string>
#include <vector>

#include "robot/hal/analyzer.hpp"

namespace we::sim {

/// Headspace of the twin's chamber and its two analyzers.
struct ChamberGasParams {
  double volume_m3 = 0.004244;  ///< LI-8200-01S headspace + tubing [m3]
  double area_m2 = 0.0318;      ///< collar area [m2]
  double temperature_k = 288.15;
  double pressure_pa = 101325.0;
  double ambient_co2_ppm = 420.0;
  double ambient_ch4_ppb = 1950.0;
  double ambient_n2o_ppb = 335.0;
  double h2o_ppm = 12000.0;
  double kappa_sealed_per_s = 0.002;  ///< saturation of a sealed closure (diffusion feedback) [1/s]
  double kappa_leak_per_s = 0.1;      ///< exchange with outside air when not sealed [1/s]
  double co2_noise_ppm = 3.5;         ///< LI-7810 1 sigma at 1 Hz (goFlux's precision)
  double ch4_noise_ppb = 0.6;
  double n2o_noise_ppb = 0.4;  ///< LI-7820
  double h2o_noise_ppm = 45.0;
  double report_rate_hz = 1.0;
};

/// C(t) = Cs + (C0 - Cs) exp(-kappa t) per gas while the chamber rests on
/// something; Cs = ambient + F / (term kappa), so the initial slope is
/// F / term with term = V P (1 - w) / (R A T), the flux term the analysis
/// uses. Raised, the chamber flushes to ambient.
class ChamberGas {
 public:
  ChamberGas(const ChamberGasParams& params, std::uint64_t seed);

  /// `flux_*` is what the soil under the chamber emits (0 outside collars).
  void step(double dt, bool resting, bool sealed, double flux_co2, double flux_ch4,
            double flux_n2o);
  void sample(double now_s, time::Time stamp);
  /// Silent: the analyzers measure on but send nothing (their network link
  /// or their MQTT broker is down).
  void set_silent(bool silent) { silent_ = silent; }

  double co2_ppm() const { return co2_; }
  double ch4_ppb() const { return ch4_; }
  double n2o_ppb() const { return n2o_; }
  double flux_term() const;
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

  ChamberGasParams params_;
  std::mt19937_64 rng_;
  double co2_, ch4_, n2o_;
  double next_sample_s_ = 0.0;
  bool silent_ = false;
  SimAnalyzer li7810_{"LI-7810"};
  SimAnalyzer li7820_{"LI-7820"};
};

}  // namespace we::sim
