#include "robot/bench/flux_benchmark.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace we::bench {
namespace {

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double percentile_abs(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  for (auto& x : v) x = std::abs(x);
  std::sort(v.begin(), v.end());
  const auto i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size()))) - 1;
  return v[std::min(i, v.size() - 1)];
}

struct GasErrors {
  std::vector<double> best, hm, lm, config_t;
  int closures = 0;
  int steps = 0;
};

}  // namespace

FluxBenchmarkResult run_flux_benchmark(const FluxBenchmarkOptions& opt) {
  FluxBenchmarkResult res;
  std::array<GasErrors, 3> errors;
  std::vector<double> ch4_with, ch4_outside, ch4_without;
  const auto wall0 = std::chrono::steady_clock::now();
  constexpr double kDt = 0.02;       // the twin's chamber step here [s]
  constexpr double kRaisedS = 10.0;  // in air before the touch-down [s]
  const gas::StepParams& steps = opt.flux.steps;
  for (int k = 0; k < opt.closures; ++k) {
    const std::uint64_t seed = opt.seed * 1000003ULL + static_cast<std::uint64_t>(k);
    std::mt19937_64 rng(seed ^ 0xa0761d6478bd642fULL);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    // The collar's undisturbed fluxes: wetland ranges (CO2 respiration,
    // CH4 over three decades, N2O small).
    sim::ChamberContact contact;
    contact.resting = true;
    contact.sealed = true;
    contact.ring = 0;
    contact.flux_co2 = 0.3 + 5.7 * u01(rng);                             // umol m-2 s-1
    contact.flux_ch4 = 0.5 * std::pow(200.0, u01(rng));                  // 0.5-100 nmol m-2 s-1
    contact.flux_n2o = 1.0 * u01(rng);                                   // nmol m-2 s-1
    const double placement = opt.max_placement_m * std::sqrt(u01(rng));  // uniform in the disc
    const double tilt = opt.max_tilt_rad * u01(rng);
    contact.placement_ratio = placement / opt.seal_radius_m;
    contact.tilt_ratio = tilt / opt.gimbal_compliance_rad;
    sim::ChamberGas chamber(opt.gas, seed);
    std::vector<gas::ClosureSample> samples;
    const double nan = std::nan("");
    const int raised_steps = static_cast<int>(std::lround(kRaisedS / kDt));
    const int closure_steps = static_cast<int>(std::lround(opt.closure_s / kDt));
    for (int i = 0; i < raised_steps + closure_steps; ++i) {
      const bool down = i >= raised_steps;
      chamber.step(kDt, down ? contact : sim::ChamberContact{});
      const double now = (i + 1) * kDt;
      chamber.sample(now, time::from_seconds(now));
      const double t = now - kRaisedS;
      for (hal::Analyzer* a : {&chamber.li7810(), &chamber.li7820()}) {
        if (auto r = a->poll(); r && down) {
          samples.push_back({t, r->co2_ppm.value_or(nan), r->ch4_ppb.value_or(nan),
                             r->n2o_ppb.value_or(nan), r->h2o_ppm.value_or(nan),
                             r->chamber_temperature_k.value_or(nan)});
        }
      }
    }
    // Bubbles, at the analyzer: the headspace's step after the tubing.
    std::vector<double> arrivals;
    for (const auto& e : chamber.ebullition_events()) {
      ++res.ebullition.events;
      arrivals.push_back(e.closure_s + opt.gas.tubing_delay_s);
    }
    if (!arrivals.empty()) ++res.ebullition.closures_with;
    const double span_from = opt.flux.dead_band_s + steps.min_window_s;
    const double span_to = opt.closure_s - steps.gap_s - steps.min_window_s;
    const bool outside = std::any_of(arrivals.begin(), arrivals.end(),
                                     [&](double a) { return a < span_from || a > span_to; });
    if (outside) ++res.ebullition.closures_outside;
    const std::array<double, 3> truth = {contact.flux_co2, contact.flux_ch4, contact.flux_n2o};
    for (int g = 0; g < 3; ++g) {
      const auto which = static_cast<gas::Gas>(g);
      const auto c = gas::closure_of(which, samples, opt.chamber, "bench");
      const auto f = gas::compute_flux(c, opt.flux);
      auto without_t = c;
      without_t.temperature_k.clear();
      const auto f_config = gas::compute_flux(without_t, opt.flux);
      auto& e = errors[static_cast<std::size_t>(g)];
      ++e.closures;
      e.steps += static_cast<int>(f.steps.size());
      if (which == gas::Gas::kCh4) {
        // A bubble is found when a rise's span holds its arrival (two close
        // bubbles can share one rise: their sum); a rise holding none is false.
        auto holds = [&](const gas::ConcentrationStep& st, double a, double margin) {
          return st.size > 0.0 && a >= st.from_s - margin && a <= st.to_s + margin;
        };
        for (double a : arrivals) {
          if (a < span_from || a > span_to) continue;
          ++res.ebullition.detectable;
          if (std::any_of(f.steps.begin(), f.steps.end(),
                          [&](const auto& st) { return holds(st, a, 2.0); }))
            ++res.ebullition.detected;
        }
        for (const auto& st : f.steps) {
          if (st.size < 0.0) {
            ++res.ebullition.false_falls;  // the twin's sealed chambers never lose gas at once
          } else if (std::none_of(arrivals.begin(), arrivals.end(),
                                  [&](double a) { return holds(st, a, steps.window_s); })) {
            ++res.ebullition.false_rises;
          }
        }
      }
      const double t = truth[static_cast<std::size_t>(g)];
      if (!(std::abs(t) > 10.0 * f.mdf)) continue;
      e.best.push_back(f.best_flux / t - 1.0);
      e.hm.push_back(f.hm.flux / t - 1.0);
      e.lm.push_back(f.lm.flux / t - 1.0);
      e.config_t.push_back(f_config.best_flux / t - 1.0);
      if (which == gas::Gas::kCh4)
        (arrivals.empty() ? ch4_without
         : outside        ? ch4_outside
                          : ch4_with)
            .push_back(e.best.back());
    }
  }
  static constexpr const char* kNames[] = {"co2", "ch4", "n2o"};
  for (std::size_t g = 0; g < 3; ++g) {
    const auto& e = errors[g];
    auto& row = res.rows[g];
    row.gas = kNames[g];
    row.closures = e.closures;
    row.graded = static_cast<int>(e.best.size());
    row.best_median = median(e.best);
    row.best_p95_abs = percentile_abs(e.best, 0.95);
    row.within_10pct =
        e.best.empty()
            ? std::nan("")
            : static_cast<double>(std::count_if(e.best.begin(), e.best.end(),
                                                [](double x) { return std::abs(x) <= 0.1; })) /
                  static_cast<double>(e.best.size());
    row.hm_median = median(e.hm);
    row.lm_median = median(e.lm);
    row.config_t_median = median(e.config_t);
    row.config_t_p95_abs = percentile_abs(e.config_t, 0.95);
    row.steps_flagged = e.steps;
  }
  res.ebullition.with_median = median(ch4_with);
  res.ebullition.with_p95_abs = percentile_abs(ch4_with, 0.95);
  res.ebullition.without_median = median(ch4_without);
  res.ebullition.outside_median = median(ch4_outside);
  res.ebullition.outside_max_abs = percentile_abs(ch4_outside, 1.0);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  res.ms_per_closure = opt.closures > 0 ? 1e3 * wall / opt.closures : 0.0;
  return res;
}

}  // namespace we::bench
