#include "robot/sim/chamber_gas.hpp"

#include <algorithm>
#include <cmath>

#include "robot/common/checks.hpp"

namespace we::sim {
namespace {

constexpr double kGasConstant = 8.314462618;  // J mol-1 K-1
/// Free-air diffusivities relative to CO2's at 273 K (Massman 1998: CO2
/// 1.385e-5, CH4 1.952e-5, N2O 1.436e-5 m2/s).
constexpr std::array<double, 3> kDiffusivityRatio = {1.0, 1.41, 1.04};
/// The gas model advances at this step at most; the twin's physics runs at
/// 250 Hz, and neither the peat nor the tubing needs more than 10 Hz [s].
constexpr double kGasStepS = 0.1;
/// A column left alone this long is back at its undisturbed profile
/// (diffusion over 0.35 m of peat settles within minutes) [s].
constexpr double kRelaxedAfterS = 3600.0;
constexpr double kRelaxStepS = 5.0;

/// Solves the tridiagonal system a[i] y[i-1] + b[i] y[i] + c[i] y[i+1] = d[i]
/// in place (Thomas algorithm; the system is diagonally dominant). `d`
/// becomes y. Hand-written: 21 unknowns, no library's call overhead is
/// worth it, and Eigen's sparse solvers would allocate on every step.
void solve_tridiagonal(std::vector<double>& a, std::vector<double>& b, std::vector<double>& c,
                       std::vector<double>& d) {
  const std::size_t n = d.size();
  for (std::size_t i = 1; i < n; ++i) {
    const double m = a[i] / b[i - 1];
    b[i] -= m * c[i - 1];
    d[i] -= m * d[i - 1];
  }
  d[n - 1] /= b[n - 1];
  for (std::size_t i = n - 1; i-- > 0;) d[i] = (d[i] - c[i] * d[i + 1]) / b[i];
}

}  // namespace

std::vector<std::string> ChamberGasParams::validate() const {
  std::vector<std::string> e;
  using common::fail;
  using common::require_non_negative;
  using common::require_positive;
  require_positive(e, "volume_m3", volume_m3);
  require_positive(e, "area_m2", area_m2);
  require_positive(e, "pressure_pa", pressure_pa);
  require_non_negative(e, "ambient_co2_ppm", ambient_co2_ppm);
  require_non_negative(e, "ambient_ch4_ppb", ambient_ch4_ppb);
  require_non_negative(e, "ambient_n2o_ppb", ambient_n2o_ppb);
  if (!(h2o_ppm >= 0.0 && h2o_ppm < 1e5)) fail(e, "h2o_ppm", "must be within [0, 1e5)", h2o_ppm);
  if (!(air_temperature_k > 200.0 && air_temperature_k < 350.0))
    fail(e, "air_temperature_k", "must be within (200, 350) K", air_temperature_k);
  require_non_negative(e, "air_temperature_sigma_k", air_temperature_sigma_k);
  require_positive(e, "air_temperature_tau_s", air_temperature_tau_s);
  require_non_negative(e, "sun_warming_k", sun_warming_k);
  require_positive(e, "warming_tau_s", warming_tau_s);
  require_non_negative(e, "thermistor_noise_k", thermistor_noise_k);
  require_positive(e, "water_table_min_m", water_table_min_m);
  if (!(water_table_max_m >= water_table_min_m && water_table_max_m <= 2.0))
    fail(e, "water_table_max_m", "must be within [water_table_min_m, 2] m", water_table_max_m);
  if (!(total_porosity > 0.0 && total_porosity < 1.0))
    fail(e, "total_porosity", "must be within (0, 1)", total_porosity);
  require_positive(e, "air_porosity_min", air_porosity_min);
  if (!(air_porosity_max >= air_porosity_min && air_porosity_max <= total_porosity))
    fail(e, "air_porosity_max", "must be within [air_porosity_min, total_porosity]",
         air_porosity_max);
  require_positive(e, "co2_free_air_diffusivity_m2_s", co2_free_air_diffusivity_m2_s);
  require_positive(e, "production_depth_m", production_depth_m);
  require_positive(e, "ch4_production_depth_m", ch4_production_depth_m);
  if (!(soil_layers >= 4 && soil_layers <= 200))
    fail(e, "soil_layers", "must be within [4, 200]", soil_layers);
  require_positive(e, "kappa_leak_per_s", kappa_leak_per_s);
  require_non_negative(e, "leak_base_per_s", leak_base_per_s);
  require_non_negative(e, "leak_at_seal_radius_per_s", leak_at_seal_radius_per_s);
  require_non_negative(e, "leak_at_compliance_per_s", leak_at_compliance_per_s);
  require_non_negative(e, "tubing_delay_s", tubing_delay_s);
  require_positive(e, "mixing_tau_s", mixing_tau_s);
  require_non_negative(e, "ebullition_per_h", ebullition_per_h);
  require_non_negative(e, "ebullition_rate_sigma_log", ebullition_rate_sigma_log);
  require_positive(e, "ebullition_median_ppb", ebullition_median_ppb);
  require_non_negative(e, "ebullition_sigma_log", ebullition_sigma_log);
  require_positive(e, "ebullition_min_ppb", ebullition_min_ppb);
  require_non_negative(e, "co2_noise_ppm", co2_noise_ppm);
  require_non_negative(e, "ch4_noise_ppb", ch4_noise_ppb);
  require_non_negative(e, "n2o_noise_ppb", n2o_noise_ppb);
  require_non_negative(e, "h2o_noise_ppm", h2o_noise_ppm);
  require_positive(e, "report_rate_hz", report_rate_hz);
  return e;
}

ChamberGas::ChamberGas(const ChamberGasParams& params, std::uint64_t seed)
    : params_(common::validated(params, "chamber gas")),
      seed_(seed),
      rng_(seed),
      event_rng_(seed ^ 0x5851f42d4c957f2dULL),
      air_rng_(seed ^ 0x14057b7ef767814fULL),
      air_drift_(params.air_temperature_sigma_k, air_rng_),
      ambient_{params.ambient_co2_ppm, params.ambient_ch4_ppb, params.ambient_n2o_ppb} {
  head_ = ambient_;
  cell_ = ambient_;
  air_t_k_ = params_.air_temperature_k + air_drift_.step(1.0, air_rng_);
  chamber_t_k_ = air_t_k_;
}

double ChamberGas::flux_term() const {
  const double w = params_.h2o_ppm * 1e-6;
  return params_.volume_m3 * params_.pressure_pa * (1.0 - w) /
         (kGasConstant * params_.area_m2 * chamber_t_k_);
}

ChamberGas::Column& ChamberGas::column(int ring, const ChamberContact& contact) {
  const std::array<double, 3> flux = {contact.flux_co2, contact.flux_ch4, contact.flux_n2o};
  auto it = columns_.find(ring);
  if (it == columns_.end()) {
    // Each collar's peat from its own stream: the same collar is the same
    // peat whatever else the twin drew before it.
    std::mt19937_64 rng(seed_ ^ (0x9e3779b97f4a7c15ULL * static_cast<std::uint64_t>(ring + 1)));
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    Column col;
    col.depth_m = params_.water_table_min_m +
                  (params_.water_table_max_m - params_.water_table_min_m) * u01(rng);
    col.air_porosity =
        params_.air_porosity_min + (params_.air_porosity_max - params_.air_porosity_min) * u01(rng);
    // Millington and Quirk (1961): D / D0 = eps^(10/3) / phi^2.
    col.diffusivity_m2_s = params_.co2_free_air_diffusivity_m2_s *
                           std::pow(col.air_porosity, 10.0 / 3.0) /
                           (params_.total_porosity * params_.total_porosity);
    // Log-normal with mean 1 (its median below it), so the mean rate over
    // collars is ebullition_per_h.
    const double s = params_.ebullition_rate_sigma_log;
    col.ebullition_per_s =
        params_.ebullition_per_h / 3600.0 *
        std::exp(s * std::normal_distribution<double>(0.0, 1.0)(rng) - 0.5 * s * s);
    const auto n = static_cast<std::size_t>(params_.soil_layers);
    const double dz = col.depth_m / static_cast<double>(n);
    for (std::size_t g = 0; g < 3; ++g) {
      auto& w = col.source[g];
      w.resize(n);
      double total = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        const double z0 = dz * static_cast<double>(i), z1 = z0 + dz;
        const double l = g == 1 ? params_.ch4_production_depth_m : params_.production_depth_m;
        w[i] = g == 1 ? std::exp(-(col.depth_m - z1) / l) - std::exp(-(col.depth_m - z0) / l)
                      : std::exp(-z0 / l) - std::exp(-z1 / l);
        total += w[i];
      }
      for (auto& v : w) v /= total;
    }
    it = columns_.emplace(ring, std::move(col)).first;
    it->second.flux = {std::nan(""), std::nan(""), std::nan("")};
  }
  Column& col = it->second;
  for (int g = 0; g < 3; ++g) {
    if (col.flux[static_cast<std::size_t>(g)] != flux[static_cast<std::size_t>(g)]) {
      col.flux[static_cast<std::size_t>(g)] = flux[static_cast<std::size_t>(g)];
      set_steady(col, g);
      col.last_s = t_s_;
    }
  }
  if (col.last_s < t_s_ - 1e-9) relax(col);
  return col;
}

void ChamberGas::set_steady(Column& col, int gas) const {
  // The undisturbed profile: no storage term, the surface at ambient; then
  // the surface flux is the sum of the sources, the collar's flux, exactly.
  const auto n = static_cast<std::size_t>(params_.soil_layers);
  const double dz = col.depth_m / static_cast<double>(n);
  const double c_air = params_.pressure_pa / (kGasConstant * params_.air_temperature_k);
  const double d = col.diffusivity_m2_s * kDiffusivityRatio[static_cast<std::size_t>(gas)];
  const double g = d * c_air / dz;
  const double gs = 2.0 * g;
  const double f = col.flux[static_cast<std::size_t>(gas)];
  const auto& source = col.source[static_cast<std::size_t>(gas)];
  auto& x = col.x[static_cast<std::size_t>(gas)];
  x.assign(n, 0.0);
  double below = f;  // flux through the face above cell i: the sources of i..n-1
  double level = ambient_[static_cast<std::size_t>(gas)] + below / gs;
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = level;
    below -= f * source[i];
    level += below / g;
  }
}

void ChamberGas::advance(Column& col, int gas, double dt, double head_capacity, double leak) {
  const auto n = static_cast<std::size_t>(params_.soil_layers);
  const auto gi = static_cast<std::size_t>(gas);
  const double dz = col.depth_m / static_cast<double>(n);
  const double c_air = params_.pressure_pa / (kGasConstant * params_.air_temperature_k);
  const double d = col.diffusivity_m2_s * kDiffusivityRatio[gi];
  const double g = d * c_air / dz;
  const double gs = 2.0 * g;
  const double cap = col.air_porosity * c_air * dz;
  const double f = col.flux[gi];
  const auto& source = col.source[gi];
  const bool coupled = head_capacity > 0.0;
  const std::size_t off = coupled ? 1 : 0;
  const std::size_t m = n + off;
  a_.assign(m, 0.0);
  b_.assign(m, 0.0);
  c_.assign(m, 0.0);
  d_.assign(m, 0.0);
  auto &a = a_, &b = b_, &c = c_, &rhs = d_;
  auto& x = col.x[gi];
  const double amb = ambient_[gi];
  if (coupled) {
    // The headspace: its capacity is the flux term (mol m-2 per unit of
    // mole fraction), fed by the surface face, leaking to outside air.
    b[0] = head_capacity / dt + gs + leak * head_capacity;
    c[0] = -gs;
    rhs[0] = head_capacity / dt * head_[gi] + leak * head_capacity * amb;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t k = i + off;
    const double up = i == 0 ? gs : g;
    const double down = i + 1 < n ? g : 0.0;
    b[k] = cap / dt + up + down;
    rhs[k] = cap / dt * x[i] + f * source[i];
    if (i == 0 && !coupled) {
      rhs[k] += gs * amb;  // the surface at ambient
    } else {
      a[k] = -up;
    }
    if (i + 1 < n) c[k] = -down;
  }
  solve_tridiagonal(a, b, c, rhs);
  for (std::size_t i = 0; i < n; ++i) x[i] = rhs[i + off];
  const double surface = coupled ? rhs[0] : amb;
  if (coupled) head_[gi] = surface;
  surface_flux_[gi] = gs * (x[0] - surface);
}

void ChamberGas::relax(Column& col) {
  const double gap = t_s_ - col.last_s;
  if (gap >= kRelaxedAfterS) {
    for (int g = 0; g < 3; ++g) set_steady(col, g);
  } else {
    const int steps = static_cast<int>(std::ceil(gap / kRelaxStepS));
    for (int s = 0; s < steps; ++s)
      for (int g = 0; g < 3; ++g) advance(col, g, gap / steps, 0.0, 0.0);
  }
  col.last_s = t_s_;
}

void ChamberGas::advance_gas(double dt, const ChamberContact& contact) {
  air_t_k_ = params_.air_temperature_k +
             air_drift_.step(std::exp(-dt / params_.air_temperature_tau_s), air_rng_);
  if (!contact.resting) {
    head_ = ambient_;  // raised: the fan flushes the chamber with outside air
    chamber_t_k_ = air_t_k_;
    surface_flux_ = {0.0, 0.0, 0.0};
    leak_per_s_ = 0.0;
  } else {
    if (!last_contact_.resting) {
      ++landings_;
      closure_s_ = 0.0;
      sun_k_ = params_.sun_warming_k * std::uniform_real_distribution<double>(0.0, 1.0)(event_rng_);
    }
    closure_s_ += dt;
    chamber_t_k_ = air_t_k_ + sun_k_ * (1.0 - std::exp(-closure_s_ / params_.warming_tau_s));
    leak_per_s_ = contact.sealed ? params_.leak_base_per_s +
                                       params_.leak_at_seal_radius_per_s * contact.placement_ratio *
                                           contact.placement_ratio +
                                       params_.leak_at_compliance_per_s * contact.tilt_ratio *
                                           contact.tilt_ratio
                                 : params_.kappa_leak_per_s;
    if (contact.ring >= 0) {
      Column& col = column(contact.ring, contact);
      const double capacity = flux_term();
      for (int g = 0; g < 3; ++g) advance(col, g, dt, capacity, leak_per_s_);
      col.last_s = t_s_ + dt;
      // Bubbles through the collar's peat into the closed chamber.
      const double p = 1.0 - std::exp(-col.ebullition_per_s * dt);
      if (p > 0.0 && std::uniform_real_distribution<double>(0.0, 1.0)(event_rng_) < p) {
        const double size =
            std::max(params_.ebullition_min_ppb,
                     params_.ebullition_median_ppb *
                         std::exp(params_.ebullition_sigma_log *
                                  std::normal_distribution<double>(0.0, 1.0)(event_rng_)));
        head_[1] += size;
        events_.push_back({landings_, contact.ring, closure_s_, size});
      }
    } else {
      // On bare ground: no collar's flux, the open rim trades with the air.
      const double decay = std::exp(-leak_per_s_ * dt);
      for (std::size_t g = 0; g < 3; ++g) head_[g] = ambient_[g] + (head_[g] - ambient_[g]) * decay;
      surface_flux_ = {0.0, 0.0, 0.0};
    }
  }
  last_contact_ = contact;
  t_s_ += dt;
  // Through the tubing: the headspace as it was tubing_delay_s ago, then
  // mixed into the cells.
  line_.push_back({t_s_, head_[0], head_[1], head_[2]});
  const double t_seen = t_s_ - params_.tubing_delay_s;
  while (line_.size() > 1 && line_[1][0] <= t_seen) line_.pop_front();
  std::array<double, 3> seen{line_.front()[1], line_.front()[2], line_.front()[3]};
  if (line_.size() > 1 && line_.front()[0] < t_seen) {
    const auto& p = line_[0];
    const auto& q = line_[1];
    const double u = (t_seen - p[0]) / (q[0] - p[0]);
    for (std::size_t g = 0; g < 3; ++g) seen[g] = p[g + 1] + u * (q[g + 1] - p[g + 1]);
  }
  const double alpha = 1.0 - std::exp(-dt / params_.mixing_tau_s);
  for (std::size_t g = 0; g < 3; ++g) cell_[g] += (seen[g] - cell_[g]) * alpha;
}

void ChamberGas::step(double dt, const ChamberContact& contact) {
  const bool changed = contact.resting != pending_contact_.resting ||
                       contact.sealed != pending_contact_.sealed ||
                       contact.ring != pending_contact_.ring;
  if (changed && pending_s_ > 0.0) {
    advance_gas(pending_s_, pending_contact_);
    pending_s_ = 0.0;
  }
  pending_contact_ = contact;
  pending_s_ += dt;
  if (pending_s_ >= kGasStepS - 1e-12) {
    advance_gas(pending_s_, pending_contact_);
    pending_s_ = 0.0;
  }
}

void ChamberGas::sample(double now_s, time::Time stamp) {
  if (now_s + 1e-9 < next_sample_s_) return;
  next_sample_s_ = now_s + 1.0 / params_.report_rate_hz;
  std::normal_distribution<double> n01(0.0, 1.0);
  hal::AnalyzerRecord a;
  a.stamp = stamp;
  a.co2_ppm = cell_[0] + params_.co2_noise_ppm * n01(rng_);
  a.ch4_ppb = cell_[1] + params_.ch4_noise_ppb * n01(rng_);
  a.h2o_ppm = params_.h2o_ppm + params_.h2o_noise_ppm * n01(rng_);
  a.cell_temperature_k = 328.15;  // LI-7810 cavity at 55 C
  a.cell_pressure_pa = 39744.0;
  a.chamber_temperature_k = chamber_t_k_ + params_.thermistor_noise_k * n01(rng_);
  hal::AnalyzerRecord b;
  b.stamp = stamp;
  b.n2o_ppb = cell_[2] + params_.n2o_noise_ppb * n01(rng_);
  b.h2o_ppm = params_.h2o_ppm + params_.h2o_noise_ppm * n01(rng_);
  b.cell_temperature_k = 328.15;
  b.cell_pressure_pa = 39826.0;
  b.chamber_temperature_k = a.chamber_temperature_k;
  if (silent_) return;  // measured (the noise streams stay as they were), not sent
  li7810_.pending_ = a;
  li7820_.pending_ = b;
}

}  // namespace we::sim
