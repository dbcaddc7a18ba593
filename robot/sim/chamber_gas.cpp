#include "robot/sim/chamber_gas.hpp"

#include <cmath>

namespace we::sim {

ChamberGas::ChamberGas(const ChamberGasParams& params, std::uint64_t seed)
    : params_(params),
      rng_(seed),
      co2_(params.ambient_co2_ppm),
      ch4_(params.ambient_ch4_ppb),
      n2o_(params.ambient_n2o_ppb) {}

double ChamberGas::flux_term() const {
  const double w = params_.h2o_ppm * 1e-6;
  return params_.volume_m3 * params_.pressure_pa * (1.0 - w) /
         (8.314462618 * params_.area_m2 * params_.temperature_k);
}

void ChamberGas::step(double dt, bool resting, bool sealed, double flux_co2, double flux_ch4,
                      double flux_n2o) {
  if (!resting) {
    co2_ = params_.ambient_co2_ppm;
    ch4_ = params_.ambient_ch4_ppb;
    n2o_ = params_.ambient_n2o_ppb;
    return;
  }
  const double kappa = sealed ? params_.kappa_sealed_per_s : params_.kappa_leak_per_s;
  const double term = flux_term();
  const double decay = std::exp(-kappa * dt);
  auto advance = [&](double& c, double ambient, double flux) {
    const double cs = ambient + flux / (term * kappa);
    c = cs + (c - cs) * decay;
  };
  advance(co2_, params_.ambient_co2_ppm, flux_co2);
  advance(ch4_, params_.ambient_ch4_ppb, flux_ch4);
  advance(n2o_, params_.ambient_n2o_ppb, flux_n2o);
}

void ChamberGas::sample(double now_s, time::Time stamp) {
  if (now_s + 1e-9 < next_sample_s_) return;
  next_sample_s_ = now_s + 1.0 / params_.report_rate_hz;
  std::normal_distribution<double> n01(0.0, 1.0);
  hal::AnalyzerRecord a;
  a.stamp = stamp;
  a.co2_ppm = co2_ + params_.co2_noise_ppm * n01(rng_);
  a.ch4_ppb = ch4_ + params_.ch4_noise_ppb * n01(rng_);
  a.h2o_ppm = params_.h2o_ppm + params_.h2o_noise_ppm * n01(rng_);
  a.cell_temperature_k = 328.15;  // LI-7810 cavity at 55 C
  a.cell_pressure_pa = 39744.0;
  hal::AnalyzerRecord b;
  b.stamp = stamp;
  b.n2o_ppb = n2o_ + params_.n2o_noise_ppb * n01(rng_);
  b.h2o_ppm = params_.h2o_ppm + params_.h2o_noise_ppm * n01(rng_);
  b.cell_temperature_k = 328.15;
  b.cell_pressure_pa = 39826.0;
  if (silent_) return;  // measured (the noise streams stay as they were), not sent
  li7810_.pending_ = a;
  li7820_.pending_ = b;
}

}  // namespace we::sim
